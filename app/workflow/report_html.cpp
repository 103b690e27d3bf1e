// The report's Markdown as one self-contained HTML page: the subset the
// report writes (headings, pipe tables, lists, paragraphs, code blocks,
// *em*, **strong**, `code`, [links](url), images with a caption paragraph,
// and <details>/<summary> lines passed through so GitHub and the page both
// collapse them). Images are embedded as data: URIs.

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "app/workflow/report_figures.hpp"
#include "app/workflow/reproduce_report.hpp"

namespace fs = std::filesystem;

namespace granrheo::workflow {

namespace {

// Readable and compact: the summary, the constants and the first figure
// fit the first two screens of a 1280 x 800 display.
constexpr const char* kStyle =
    "body{font-family:system-ui,sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;line-height:1.4;"
    "color:#222}h1{font-size:165%;margin:.3em 0}h2{border-bottom:1px solid #ddd;padding-bottom:.1em;"
    "margin:1.1em 0 .5em}h3{font-size:105%;margin:1.2em 0 .4em}p{margin:.5em 0}"
    "table{border-collapse:collapse;margin:.6em 0;font-size:85%;line-height:1.25;display:block;overflow-x:auto}"
    "td,th{border:1px solid #bbb;padding:1px 6px;text-align:left;vertical-align:top;white-space:nowrap}"
    "th{background:#eee}tr:nth-child(even) td{background:#fafafa}li{margin:.1em 0}"
    "table+ul{font-size:85%;margin:.3em 0}"
    "pre{background:#f6f6f6;padding:.5em;overflow:auto}code{background:#f3f3f3;padding:0 2px}"
    "figure{margin:.6em 0 1.6em}figure img{max-width:100%;height:auto;border:1px solid #ddd}"
    "figcaption{font-size:92%;max-width:800px;margin-top:.3em}"
    "details{margin:.6em 0;border:1px solid #ddd;border-radius:4px;padding:.3em .8em}"
    "summary{cursor:pointer;font-weight:bold}";

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

// The closing `mark` of a span opened at `from`, with something inside and
// no space just inside it; npos when there is none (the mark is then text).
std::size_t Closing(const std::string& s, std::size_t from, const std::string& mark) {
  if (from >= s.size() || s[from] == ' ') return std::string::npos;
  for (std::size_t at = s.find(mark, from); at != std::string::npos; at = s.find(mark, at + 1))
    if (at > from && s[at - 1] != ' ' && (mark != "*" || at + 1 >= s.size() || s[at + 1] != '*')) return at;
  return std::string::npos;
}

// Escapes s and renders `code`, [text](url), **strong** and *em*.
std::string Inline(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '`') {
      if (const auto end = s.find('`', i + 1); end != std::string::npos) {
        o += "<code>" + Escape(s.substr(i + 1, end - i - 1)) + "</code>";
        i = end;
        continue;
      }
    } else if (s[i] == '[') {
      const auto mid = s.find("](", i);
      const auto end = mid == std::string::npos ? mid : s.find(')', mid);
      if (end != std::string::npos && s.find('[', i + 1) > mid) {
        o += "<a href=\"" + Escape(s.substr(mid + 2, end - mid - 2)) + "\">" + Inline(s.substr(i + 1, mid - i - 1)) + "</a>";
        i = end;
        continue;
      }
    } else if (s.compare(i, 2, "**") == 0) {
      if (const auto end = Closing(s, i + 2, "**"); end != std::string::npos) {
        o += "<strong>" + Inline(s.substr(i + 2, end - i - 2)) + "</strong>";
        i = end + 1;
        continue;
      }
    } else if (s[i] == '*') {
      if (const auto end = Closing(s, i + 1, "*"); end != std::string::npos) {
        o += "<em>" + Inline(s.substr(i + 1, end - i - 1)) + "</em>";
        i = end;
        continue;
      }
    }
    o += Escape(std::string(1, s[i]));
  }
  return o;
}

std::vector<std::string> Cells(const std::string& row) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|') {
      cells.push_back(cur);
      cur.clear();
    } else {
      cur += row[i];
    }
  }
  for (auto& c : cells) {
    const auto b = c.find_first_not_of(' ');
    c = b == std::string::npos ? "" : c.substr(b, c.find_last_not_of(' ') - b + 1);
  }
  return cells;
}

bool IsRawHtml(const std::string& line) {
  return line.starts_with("<details") || line.starts_with("</details>") || line.starts_with("<summary");
}

// Line by line: one open block at a time (paragraph, list, table, code,
// a figure's caption); a figure waits for the paragraph that captions it.
class HtmlWriter {
 public:
  explicit HtmlWriter(fs::path base) : base_(std::move(base)) {}

  void Line(const std::string& line) {
    if (block_ == kPre) return PreLine(line);
    if (line.empty()) return Flush();
    if (!figure_.empty() && block_ != kCaption) {
      if (line.starts_with("**Fig")) {
        block_ = kCaption;
        return Text(line);
      }
      CloseFigure("");
    }
    if (line.starts_with("```")) return OpenPre();
    if (IsRawHtml(line)) return Raw(line);
    if (line.starts_with("#")) return Heading(line);
    if (line.starts_with("|")) return TableRow(line);
    if (line.starts_with("- ")) return ListItem(line.substr(2));
    if (line.starts_with("![")) return Image(line);
    if (block_ == kList || block_ == kTable) Flush();
    if (block_ == kNone) block_ = kPara;
    Text(line);
  }

  std::string Finish(const std::string& title) {
    if (block_ == kPre) h_ << "</pre>\n";
    else Flush();
    if (!figure_.empty()) CloseFigure("");
    return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + Escape(title) + "</title>\n<style>" +
           kStyle + "</style>\n</head><body>\n" + h_.str() + "</body></html>\n";
  }

 private:
  enum Block { kNone, kPara, kList, kTable, kPre, kCaption };

  void Text(const std::string& line) { para_ += (para_.empty() ? "" : " ") + line; }

  // Closes the open block (a caption closes its figure).
  void Flush() {
    if (block_ == kCaption) CloseFigure(para_);
    else if (block_ == kPara && !para_.empty()) h_ << "<p>" << Inline(para_) << "</p>\n";
    else if (block_ == kList) h_ << "</ul>\n";
    else if (block_ == kTable) h_ << "</table>\n";
    para_.clear();
    block_ = kNone;
  }

  void Raw(const std::string& line) {
    Flush();
    h_ << line << "\n";
  }

  void OpenPre() {
    Flush();
    h_ << "<pre>";
    block_ = kPre;
  }
  void PreLine(const std::string& line) {
    if (!line.starts_with("```")) return void(h_ << Escape(line) << "\n");
    h_ << "</pre>\n";
    block_ = kNone;
  }

  void Heading(const std::string& line) {
    Flush();
    const std::size_t level = line.find_first_not_of('#');
    h_ << "<h" << level << ">" << Inline(line.substr(level + 1)) << "</h" << level << ">\n";
  }

  void TableRow(const std::string& line) {
    if (block_ != kTable) {
      Flush();
      h_ << "<table>\n";
      block_ = kTable;
      header_ = true;
    }
    if (line.starts_with("|---")) return;
    const char* tag = header_ ? "th" : "td";
    h_ << "<tr>";
    for (const auto& c : Cells(line)) h_ << "<" << tag << ">" << Inline(c) << "</" << tag << ">";
    h_ << "</tr>\n";
    header_ = false;
  }

  void ListItem(const std::string& item) {
    if (block_ != kList) {
      Flush();
      h_ << "<ul>\n";
      block_ = kList;
    }
    h_ << "<li>" << Inline(item) << "</li>\n";
  }

  // "![alt](figures/x.png)": the PNG embedded; the caption comes next.
  void Image(const std::string& line) {
    Flush();
    const auto close = line.find("](");
    alt_ = line.substr(2, close - 2);
    const std::string src = line.substr(close + 2, line.rfind(')') - close - 2);
    figure_ = "<figure><img alt=\"" + Escape(alt_) + "\" src=\"data:image/png;base64," +
              Base64(ReadFileOrEmpty(base_ / src)) + "\">";
  }

  // The waiting figure with `caption` ("": its alt text).
  void CloseFigure(const std::string& caption) {
    h_ << figure_ << "<figcaption>" << Inline(caption.empty() ? alt_ : caption) << "</figcaption></figure>\n";
    figure_.clear();
  }

  fs::path base_;
  std::ostringstream h_;
  Block block_ = kNone;
  bool header_ = false;
  std::string para_, figure_, alt_;
};

}  // namespace

std::string Base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8 | (unsigned char)bytes[i + 2];
    out += {k[v >> 18], k[v >> 12 & 63], k[v >> 6 & 63], k[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[i] << 16;
    out += {k[v >> 18], k[v >> 12 & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8;
    out += {k[v >> 18], k[v >> 12 & 63], k[v >> 6 & 63], '='};
  }
  return out;
}

std::string MarkdownToHtml(const std::string& md, const fs::path& base) {
  HtmlWriter w(base);
  std::istringstream in(md);
  std::string title = "granrheo report";
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("# ") && title == "granrheo report") title = line.substr(2);
    w.Line(line);
  }
  std::string plain;  // the title without Markdown marks
  for (char c : title)
    if (c != '`' && c != '*') plain += c;
  return w.Finish(plain);
}

}  // namespace granrheo::workflow
