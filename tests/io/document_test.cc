// The report document model: one Markdown and one HTML writer that carry the same text.

#include "chaintune/io/document.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <string>

namespace chaintune::io {
namespace {

// The text a reader sees: tags dropped, entities decoded, whitespace collapsed.
std::string visible_html(std::string h) {
  const auto body = h.find("<body>");
  h = h.substr(body + 6, h.find("<script>") - body - 6);
  h = std::regex_replace(h, std::regex("</?(a|code|strong)( [^>]*)?>"), "");  // inline: no gap
  h = std::regex_replace(h, std::regex("<[^>]*>"), " ");
  for (const auto& [entity, ch] : {std::pair{"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}})
    h = std::regex_replace(h, std::regex(entity), ch);
  return std::regex_replace(std::regex_replace(h, std::regex("\\s+"), " "), std::regex("^ | $"), "");
}
// The same of Markdown: its syntax dropped (headings, list marks, table rules, spans).
std::string visible_markdown(std::string m) {
  m = std::regex_replace(m, std::regex("!\\[[^\\]]*\\]\\([^)]*\\)"), " ");  // images: their alt text is not shown
  m = std::regex_replace(m, std::regex("\\[([^\\]]*)\\]\\([^)]*\\)"), "$1");
  m = std::regex_replace(m, std::regex("(^|\\n)(#+|-) "), "$1 ");
  m = std::regex_replace(m, std::regex("\\|(---\\|)+"), " ");
  // Table rows: the cell rules go, an escaped \| is a |.
  std::string rows;
  for (std::size_t start = 0; start < m.size();) {
    const std::size_t end = std::min(m.find('\n', start), m.size());
    std::string line = m.substr(start, end - start);
    if (!line.empty() && line[0] == '|') {
      line = std::regex_replace(line, std::regex("\\\\\\|"), "\x01");
      line = std::regex_replace(line, std::regex("\\|"), " ");
      line = std::regex_replace(line, std::regex("\x01"), "|");
    }
    rows += line + "\n";
    start = end + 1;
  }
  m = std::regex_replace(rows, std::regex("`|\\*\\*"), "");
  return std::regex_replace(std::regex_replace(m, std::regex("\\s+"), " "), std::regex("^ | $"), "");
}

Document every_block() {
  Document d("A <title>");
  d.heading(1, "Report of `a|b.toml`");
  d.paragraph("**Verdict: PASS.** The run `x < y` & done; see [the stage](stage/report.html).");
  d.note("3 samples beyond the bounds.");
  d.list({"first `code`", "second <b>"});
  d.table({"A caption", {"name", "value"}, {{"a|b", "1"}, {"`c`", "not settled"}}});
  d.heading(2, "Figures").figure("f.png", "The figure").figure("g.png");
  return d;
}

TEST(Document, BothWritersCarryTheSameText) {
  const Document d = every_block();
  EXPECT_EQ(visible_html(html(d)), visible_markdown(markdown(d)));
}

TEST(Document, HtmlEscapesUserTextAndMarksItsSpans) {
  const std::string h = html(every_block());
  EXPECT_NE(h.find("<title>A &lt;title&gt;</title>"), std::string::npos);
  EXPECT_NE(h.find("<li>second &lt;b&gt;</li>"), std::string::npos);
  EXPECT_NE(h.find("<code>x &lt; y</code> &amp; done"), std::string::npos);
  EXPECT_NE(h.find("<strong>Verdict: PASS.</strong>"), std::string::npos);
  EXPECT_NE(h.find("<a href=\"stage/report.html\">the stage</a>"), std::string::npos);
  EXPECT_NE(h.find("<figcaption>The figure</figcaption><img src=\"f.png\" alt=\"The figure\">"), std::string::npos);
  EXPECT_EQ(h.find("<b>"), std::string::npos);
}

TEST(Document, MarkdownKeepsTablesIntactAndEndsWithOneNewline) {
  const std::string m = markdown(every_block());
  EXPECT_NE(m.find("| a\\|b | 1 |\n"), std::string::npos);  // a | in a cell would split the row
  EXPECT_NE(m.find("| name | value |\n|---|---|\n"), std::string::npos);
  EXPECT_NE(m.find("**The figure**\n\n![The figure](f.png)"), std::string::npos);
  EXPECT_NE(m.find("![g.png](g.png)"), std::string::npos);
  ASSERT_GE(m.size(), 2u);
  EXPECT_EQ(m.back(), '\n');
  EXPECT_NE(m[m.size() - 2], '\n');
}

TEST(Document, NoFiguresSaysWhy) {
  Document d("t");
  d.figures({}, "gnuplot is not installed here");
  EXPECT_NE(markdown(d).find("No figures: gnuplot is not installed here; the tables above are complete."),
            std::string::npos);
  EXPECT_NE(html(d).find("<p class=\"note\">No figures"), std::string::npos);
}

}  // namespace
}  // namespace chaintune::io
