#include "chaintune/io/document.h"

namespace chaintune::io {

Document& Document::heading(int level, std::string text) {
  blocks_.push_back({Block::Kind::kHeading, level, std::move(text), {}, {}, {}});
  return *this;
}
Document& Document::paragraph(std::string text) {
  blocks_.push_back({Block::Kind::kParagraph, 0, std::move(text), {}, {}, {}});
  return *this;
}
Document& Document::note(std::string text) {
  blocks_.push_back({Block::Kind::kNote, 0, std::move(text), {}, {}, {}});
  return *this;
}
Document& Document::list(std::vector<std::string> items) {
  blocks_.push_back({Block::Kind::kList, 0, {}, {}, std::move(items), {}});
  return *this;
}
Document& Document::table(ReportTable t) {
  blocks_.push_back({Block::Kind::kTable, 0, {}, {}, {}, std::move(t)});
  return *this;
}
Document& Document::figure(std::string file, std::string caption) {
  blocks_.push_back({Block::Kind::kFigure, 0, std::move(file), std::move(caption), {}, {}});
  return *this;
}
Document& Document::figures(const std::vector<std::string>& files, const std::string& why_none) {
  if (files.empty()) note("No figures: " + why_none + "; the tables above are complete.");
  for (const auto& f : files) figure(f);
  return *this;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

// Inline text as HTML: escaped, `code` as <code>, **strong** as <strong> (an unclosed span
// closes at the end), [text](href) as a link.
std::string inline_html(const std::string& text) {
  std::string out;
  bool code = false, strong = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (!code && c == '[') {
      const std::size_t close = text.find("](", i);
      const std::size_t end = close == std::string::npos ? close : text.find(')', close);
      if (end != std::string::npos && text.find('[', i + 1) > close) {
        out += "<a href=\"" + html_escape(text.substr(close + 2, end - close - 2)) + "\">" +
               inline_html(text.substr(i + 1, close - i - 1)) + "</a>";
        i = end;
        continue;
      }
    }
    if (c == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && c == '*' && i + 1 < text.size() && text[i + 1] == '*') {
      out += strong ? "</strong>" : "<strong>";
      strong = !strong;
      ++i;
    } else {
      out += html_escape(std::string(1, c));
    }
  }
  if (code) out += "</code>";
  if (strong) out += "</strong>";
  return out;
}

std::string html_table(const ReportTable& t) {
  std::string h = t.caption.empty() ? "" : "<p>" + inline_html(t.caption) + "</p>\n";
  // Prose columns read left to right, with room: names and explanations (their headers too).
  const auto wide = [](const std::string& head) { return head == "why" || head == "explanation" || head == "detail"; };
  const auto prose = [&wide](const std::string& head) {
    return wide(head) || head == "variant" || head == "design" || head == "verify verdict" || head == "check" ||
           head == "mode";
  };
  h += "<table><tr>";
  for (const auto& c : t.header) h += (prose(c) ? "<th style=\"text-align:left\">" : "<th>") + inline_html(c) + "</th>";
  h += "</tr>\n";
  for (const auto& r : t.rows) {
    h += "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) {
      const std::string head = i < t.header.size() ? t.header[i] : "";
      h += (wide(head) ? "<td style=\"text-align:left;min-width:14em\">" : prose(head) ? "<td style=\"text-align:left\">" : "<td>") +
           inline_html(r[i]) + "</td>";
    }
    h += "</tr>\n";
  }
  return h + "</table>\n";
}

}  // namespace

std::string markdown_table(const ReportTable& t) {
  std::string md;
  if (!t.caption.empty()) md += t.caption + "\n\n";
  const auto line = [](const std::vector<std::string>& cells) {
    std::string l = "|";
    for (const auto& c : cells) {
      std::string e;
      for (char ch : c) e += ch == '|' ? std::string("\\|") : std::string(1, ch);
      l += " " + e + " |";
    }
    return l + "\n";
  };
  md += line(t.header);
  md += "|";
  for (std::size_t i = 0; i < t.header.size(); ++i) md += "---|";
  md += "\n";
  for (const auto& r : t.rows) md += line(r);
  return md + "\n";
}

std::string markdown(const Document& d) {
  std::string md;
  for (const Block& b : d.blocks()) {
    switch (b.kind) {
      case Block::Kind::kHeading: md += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n"; break;
      case Block::Kind::kParagraph:
      case Block::Kind::kNote: md += b.text + "\n\n"; break;
      case Block::Kind::kList:
        for (const auto& item : b.items) md += "- " + item + "\n";
        md += "\n";
        break;
      case Block::Kind::kTable: md += markdown_table(b.table); break;
      case Block::Kind::kFigure:
        if (!b.caption.empty()) md += "**" + b.caption + "**\n\n";
        md += "![" + (b.caption.empty() ? b.text : b.caption) + "](" + b.text + ")\n\n";
        break;
    }
  }
  // One final newline, not a blank line.
  while (md.size() >= 2 && md[md.size() - 1] == '\n' && md[md.size() - 2] == '\n') md.pop_back();
  return md;
}

std::string html(const Document& d) {
  std::string body;
  for (const Block& b : d.blocks()) {
    switch (b.kind) {
      case Block::Kind::kHeading: {
        const std::string h = std::string("h").append(std::to_string(b.level));
        body += "<" + h + ">" + inline_html(b.text) + "</" + h + ">\n";
        break;
      }
      case Block::Kind::kParagraph: body += "<p>" + inline_html(b.text) + "</p>\n"; break;
      case Block::Kind::kNote: body += "<p class=\"note\">" + inline_html(b.text) + "</p>\n"; break;
      case Block::Kind::kList:
        body += "<ul>\n";
        for (const auto& item : b.items) body += "<li>" + inline_html(item) + "</li>\n";
        body += "</ul>\n";
        break;
      case Block::Kind::kTable: body += html_table(b.table); break;
      case Block::Kind::kFigure:
        // The caption above its figure, as report.md has it.
        body += "<figure>";
        if (!b.caption.empty()) body += "<figcaption>" + inline_html(b.caption) + "</figcaption>";
        body += "<img src=\"" + html_escape(b.text) + "\" alt=\"" + html_escape(b.caption.empty() ? b.text : b.caption) +
                "\"></figure>\n";
        break;
    }
  }
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html_escape(d.title()) +
         "</title>\n<style>body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}"
         "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;text-align:right}"
         "th{background:#eee}td:first-child{text-align:left}img{max-width:100%;display:block;margin:1em 0}"
         "figure{margin:1em 0}figcaption{font-weight:bold;margin-top:1.5em}"
         ".note{color:#555}</style></head>\n<body>\n" +
         body +
         // A marker a browser test reads: how many images failed to load once the page has loaded.
         "<script>window.addEventListener('load',function(){var b=0;for(var i of document.images)"
         "{if(!i.complete||i.naturalWidth===0)b++;}document.body.setAttribute('data-broken-images',b);"
         "document.body.setAttribute('data-images',document.images.length);});</script>\n</body></html>\n";
}

}  // namespace chaintune::io
