#pragma once
// What the tests of the chaintune executable share: running it, temporary folders, files.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace chaintune::testing {

namespace fs = std::filesystem;
inline const std::string kBinary = CHAINTUNE_BINARY;
inline const std::string kPaper = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/paper/study.toml";

struct Result {
  int code;
  std::string err;
};

// A word for the test's own shell, single-quoted: whatever it holds ($(...), `...`, quotes) reaches
// chaintune as it is written.
inline std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs chaintune with `args` (words for a shell), in the folder `cwd` when one is given.
// `env`: assignments put before the command (CHAINTUNE_TEST_SIGNAL=3, for an injected stop).
inline Result run(const std::string& args, const fs::path& cwd = {}, const std::string& env = "") {
  const fs::path err = fs::temp_directory_path() / ("chaintune_cli_err_" + std::to_string(::getpid()));
  const std::string cd = cwd.empty() ? "" : "cd " + sh_quote(cwd.string()) + " && ";
  const std::string cmd = cd + (env.empty() ? "" : env + " ") + kBinary + " " + args + " >/dev/null 2>" + err.string();
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(err);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

inline fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("chaintune_cli_" + name + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A tool the tests need and CI installs (scripts/install-deps.sh): gnuplot draws every figure,
// Chromium opens every report. Missing, the test fails with what to install, rather than
// failing on a missing figure or skipping the browser check.
inline bool have_tool(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}
#define REQUIRE_TOOL(tool, package)                                                                     \
  ASSERT_TRUE(have_tool(tool)) << tool << " is a test dependency: install the Debian package " << package \
                               << " (scripts/install-deps.sh does)"

// Opens an HTML page in headless Chromium and returns the DOM once loaded (empty when Chromium
// is missing). html_page() marks <body> with data-images and data-broken-images on load.
inline std::string browser_dom(const fs::path& page, const fs::path& dump) {
  if (std::system("command -v chromium >/dev/null 2>&1") != 0) return "";
  // A profile of its own: two Chromiums on one profile (tests run in parallel) hand the page to
  // each other instead of loading it.
  const fs::path profile = dump.string() + ".profile";
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --user-data-dir=" + profile.string() +
                          " --virtual-time-budget=5000 --dump-dom file://" + fs::absolute(page).string() + " > " +
                          dump.string() + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  std::error_code ec;
  fs::remove_all(profile, ec);
  if (status != 0) return "";
  return read_file(dump);
}

}  // namespace chaintune::testing
