#pragma once
// Bad user input is reported by one exception type with a precise, one-line message
// (STYLE.md: three tiers of errors). Expected numerical outcomes never throw.

#include <stdexcept>
#include <string>
#include <string_view>

namespace chaintune {

// Where a value came from: a file and line (line 0 when unknown), and its key path.
struct SourceLocation {
  std::string file;      // study file path, or "--set" for a command-line override
  int line = 0;          // 1-based; 0 when the value has no line (e.g. a missing key)
  std::string key_path;  // e.g. "controller.sub1.l"
};

// Thrown for bad user input: the message reads
//   FILE:LINE: key.path: expected <expected>, got <got>
// on one line (control characters escaped).
class InputError : public std::runtime_error {
 public:
  InputError(SourceLocation where, const std::string& expected, const std::string& got);
  // For errors that are not about one value (e.g. an unreadable file).
  explicit InputError(const std::string& message);

  [[nodiscard]] const SourceLocation& where() const { return where_; }
  // The same error placed in `file` when it names none (a value built in code, such as a Monte
  // Carlo sample or a tuner's scenario, checked by a library that does not know the file): its
  // key and line stay; a message that is a sentence keeps its words and gains the file.
  [[nodiscard]] InputError located(const std::string& file) const;
  // The same error with `context: ` before its message (which run of a sweep, say), keeping
  // its file, line and key.
  [[nodiscard]] InputError prefixed(const std::string& context) const;
  // The same expected and got at `where` (a check made in code, placed at the file's line).
  [[nodiscard]] InputError relocated(SourceLocation where) const;
  // A sentence about `where` (an unreadable file, a TOML syntax error): the message as given,
  // with the file, line and key kept for a program to read.
  [[nodiscard]] static InputError at(SourceLocation where, const std::string& message);

 private:
  SourceLocation where_;
  std::string expected_, got_;
  bool structured_ = false;
};

// Control characters (newline, escape, ...) written as JSON writes them (\n, \u001b), so that
// a message echoing a key, a value or a path stays one line and sends nothing to a terminal.
[[nodiscard]] std::string escape_control(std::string_view text);

// Formats a number for messages: shortest form that round-trips.
[[nodiscard]] std::string format_number(double x);

}  // namespace chaintune
