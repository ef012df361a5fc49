#include "drivers/text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace cc::drivers {

namespace {
// `s` with every byte for which `replacement` gives a non-empty text replaced by that text.
template <class Replacement>
std::string replace_bytes(const std::string& s, Replacement replacement) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const std::string r = replacement(static_cast<unsigned char>(c));
    if (r.empty()) out += c;
    else out += r;
  }
  return out;
}
}  // namespace

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == std::floor(v) && std::fabs(v) < 1e7) return std::to_string(static_cast<long long>(v));
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string approx(double v, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

std::string toml_quote(const std::string& s) {
  return "\"" + replace_bytes(s, [](unsigned char c) -> std::string {
           if (c == '"') return "\\\"";
           if (c == '\\') return "\\\\";
           if (c == '\n') return "\\n";
           if (c == '\t') return "\\t";
           if (c == '\r') return "\\r";
           if (c >= 0x20 && c != 0x7f) return "";
           char buf[8];
           std::snprintf(buf, sizeof buf, "\\u%04x", c);
           return buf;
         }) + "\"";
}

std::string escape_xml(const std::string& s) {
  return replace_bytes(s, [](unsigned char c) -> std::string {
    switch (c) {
      case '&': return "&amp;";
      case '<': return "&lt;";
      case '>': return "&gt;";
      case '"': return "&quot;";
      case '\'': return "&apos;";
      default: return "";
    }
  });
}

std::string wrap(const std::string& text, std::size_t width, std::size_t indent, std::size_t first_column) {
  std::string out;
  std::size_t col = first_column;
  bool line_empty = true;
  std::istringstream paragraphs(text);
  bool first_paragraph = true;
  for (std::string para; std::getline(paragraphs, para);) {
    if (!first_paragraph) {
      out.append(1, '\n').append(indent, ' ');
      col = indent;
      line_empty = true;
    }
    first_paragraph = false;
    std::istringstream words(para);
    for (std::string w; words >> w;) {
      if (!line_empty && col + 1 + w.size() > width) {
        out.append(1, '\n').append(indent, ' ');
        col = indent;
        line_empty = true;
      }
      if (!line_empty) {
        out += ' ';
        ++col;
      }
      out += w;
      col += w.size();
      line_empty = false;
    }
  }
  return out;
}

}  // namespace cc::drivers
