#pragma once
// One report document model for every report chaintune writes (verify, tune, Monte Carlo,
// sweep, pipeline): headings, paragraphs, notes, lists, tables and figures, with one Markdown
// writer (report.md, verify.md) and one HTML writer (report.html, a self-contained page).
//
// Text is inline text: `code` spans, **strong** spans and [text](href) links, which Markdown
// keeps as written and HTML turns into <code>, <strong> and <a>; everything else is escaped for
// HTML. Table cells are
// inline text too.

#include <string>
#include <vector>

namespace chaintune::io {

// A table: a caption (a paragraph before it, may be empty), a header and rows of cells.
struct ReportTable {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct Block {
  enum class Kind { kHeading, kParagraph, kNote, kList, kTable, kFigure };
  Kind kind;
  int level = 0;                   // heading: 1..3
  std::string text;                // heading, paragraph, note; figure: its file (relative)
  std::string caption;             // figure: a caption (empty: none)
  std::vector<std::string> items;  // list
  ReportTable table;               // table
};

class Document {
 public:
  explicit Document(std::string title) : title_(std::move(title)) {}
  Document& heading(int level, std::string text);
  Document& paragraph(std::string text);
  Document& note(std::string text);  // a paragraph set apart (a remark on the page)
  Document& list(std::vector<std::string> items);
  Document& table(ReportTable t);
  Document& figure(std::string file, std::string caption = "");
  // The figures of a report, or the note that there are none, and why ("gnuplot is not
  // installed here").
  Document& figures(const std::vector<std::string>& files, const std::string& why_none);
  [[nodiscard]] const std::string& title() const { return title_; }
  [[nodiscard]] const std::vector<Block>& blocks() const { return blocks_; }

 private:
  std::string title_;  // the page's title (HTML <title>); the first heading is the document's own
  std::vector<Block> blocks_;
};

[[nodiscard]] std::string markdown(const Document& d);
[[nodiscard]] std::string html(const Document& d);
// A table alone, as the Markdown writer writes it (what `chaintune sweep` prints).
[[nodiscard]] std::string markdown_table(const ReportTable& t);

// Text for HTML: <, >, & and " escaped.
[[nodiscard]] std::string html_escape(const std::string& s);

}  // namespace chaintune::io
