#include "report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace regard::studies::internal {

std::string Base64(std::string_view in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 | static_cast<unsigned char>(in[i + 1]) << 8 |
                       static_cast<unsigned char>(in[i + 2]);
    out += kAlphabet[v >> 18 & 63], out += kAlphabet[v >> 12 & 63], out += kAlphabet[v >> 6 & 63],
        out += kAlphabet[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += kAlphabet[v >> 18 & 63], out += kAlphabet[v >> 12 & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 | static_cast<unsigned char>(in[i + 1]) << 8;
    out += kAlphabet[v >> 18 & 63], out += kAlphabet[v >> 12 & 63], out += kAlphabet[v >> 6 & 63], out += '=';
  }
  return out;
}

std::string Escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Page(const std::string& title, const std::string& body, const std::string& nav) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + Escape(title) +
         "</title>\n<style>\n"
         "body{font:15px/1.45 system-ui,sans-serif;margin:2em auto;max-width:1100px;color:#222;padding:0 "
         "1em}\n"
         "h1{font-size:1.6em}h2{font-size:1.2em;margin-top:2em;border-bottom:1px solid #ddd}\n"
         "nav{font-size:.9em;padding:.4em 0;border-bottom:1px solid #ddd}nav a{margin-right:1em}\n"
         // A table wider than the page scrolls inside its own box instead of spilling past it.
         "table{border-collapse:collapse;margin:.5em 0;display:block;max-width:100%;overflow-x:auto}"
         "td,th{padding:.2em .6em;border-bottom:1px solid #eee;"
         "text-align:right;vertical-align:top}td:first-child,th:first-child{text-align:left}\n"
         ".maps{display:flex;flex-wrap:wrap;gap:12px}"
         "figure{margin:0;text-align:center}figcaption{font-size:.85em;color:#444;text-align:center}\n"
         ".maps "
         "img{background:#333;image-rendering:pixelated}.bad{color:#b00}.note{color:#666;font-size:.9em}\n"
         "svg text{font:12px system-ui,sans-serif}\n"
         "</style></head><body>\n" +
         (nav.empty() ? std::string() : "<nav>" + nav + "</nav>\n") + body + "\n</body></html>\n";
}

std::string NavLinks(const std::string& index, const std::string& study,
                     const std::vector<std::pair<std::string, std::string>>& files) {
  std::string html = "<a href=\"" + Escape(index) + "\">&larr; study " + Escape(study) + "</a>";
  if (files.empty()) return html;
  html += "data:";
  for (const auto& [label, path] : files)
    html += " <a href=\"" + Escape(path) + "\">" + Escape(label) + "</a>";
  return html;
}

std::string Count(std::size_t n, const std::string& singular, const std::string& plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

std::string PngImage(std::string_view png, const std::string& alt, int width, bool square) {
  return "<img alt=\"" + Escape(alt) + "\" width=\"" + std::to_string(width) + "\"" +
         (square ? " height=\"" + std::to_string(width) + "\"" : std::string()) +
         " src=\"data:image/png;base64," + Base64(png) + "\">";
}

std::string Cell(double v, int digits) {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string BarChart(const std::vector<std::pair<std::string, double>>& bars, const std::string& unit) {
  if (bars.empty()) return "<p class=\"note\">nothing to show</p>";
  double top = 0;
  for (const auto& [l, v] : bars) top = std::max(top, v);
  const int row = 20, label = 260, plot = 560;
  std::string s = "<svg width=\"" + std::to_string(label + plot + 80) + "\" height=\"" +
                  std::to_string(row * static_cast<int>(bars.size()) + 10) + "\" role=\"img\">";
  int y = 4;
  for (const auto& [l, v] : bars) {
    const int w = top > 0 ? static_cast<int>(std::lround(plot * v / top)) : 0;
    s += "<text x=\"" + std::to_string(label - 6) + "\" y=\"" + std::to_string(y + 13) +
         "\" text-anchor=\"end\">" + Escape(l) + "</text>";
    s += "<rect x=\"" + std::to_string(label) + "\" y=\"" + std::to_string(y + 2) + "\" width=\"" +
         std::to_string(std::max(w, 1)) + "\" height=\"" + std::to_string(row - 6) + "\" fill=\"#3b528b\"/>";
    s += "<text x=\"" + std::to_string(label + w + 4) + "\" y=\"" + std::to_string(y + 13) + "\">" +
         Cell(v, v >= 10 ? 1 : 2) + " " + Escape(unit) + "</text>";
    y += row;
  }
  return s + "</svg>";
}

std::string Histogram(const std::vector<double>& values, double bin, const std::string& unit) {
  if (values.empty() || !(bin > 0)) return "<p class=\"note\">nothing to show</p>";
  const double hi = *std::max_element(values.begin(), values.end());
  const auto bins = static_cast<std::size_t>(std::min(60.0, std::floor(hi / bin) + 1));
  std::vector<int> count(bins, 0);
  for (double v : values) ++count[std::min(bins - 1, static_cast<std::size_t>(std::max(0.0, v / bin)))];
  const int top = *std::max_element(count.begin(), count.end());
  const int w = 640, h = 160, bw = w / static_cast<int>(bins);
  std::string s =
      "<svg width=\"" + std::to_string(w + 40) + "\" height=\"" + std::to_string(h + 40) + "\" role=\"img\">";
  for (std::size_t b = 0; b < bins; ++b) {
    const int bh = top > 0 ? h * count[b] / top : 0;
    s += "<rect x=\"" + std::to_string(20 + static_cast<int>(b) * bw) + "\" y=\"" +
         std::to_string(h - bh + 5) + "\" width=\"" + std::to_string(std::max(1, bw - 1)) + "\" height=\"" +
         std::to_string(bh) + "\" fill=\"#21918c\"><title>" + Cell(static_cast<double>(b) * bin, 0) + "–" +
         Cell(static_cast<double>(b + 1) * bin, 0) + " " + Escape(unit) + ": " + std::to_string(count[b]) +
         "</title></rect>";
  }
  for (std::size_t b = 0; b <= bins; b += std::max<std::size_t>(1, bins / 8))
    s += "<text x=\"" + std::to_string(20 + static_cast<int>(b) * bw) + "\" y=\"" + std::to_string(h + 22) +
         "\" text-anchor=\"middle\">" + Cell(static_cast<double>(b) * bin, 0) + "</text>";
  s += "<text x=\"" + std::to_string(w + 20) + "\" y=\"" + std::to_string(h + 36) +
       "\" text-anchor=\"end\">" + Escape(unit) + " (highest bar: " + std::to_string(top) + ")</text>";
  return s + "</svg>";
}

std::string Timeline(const std::vector<ViewingEvent>& events, Timestamp start, double duration_s,
                     const std::vector<std::string>& rows) {
  if (rows.empty() || !(duration_s > 0)) return "<p class=\"note\">nothing to show</p>";
  std::map<std::string, int> row_of;
  for (std::size_t i = 0; i < rows.size(); ++i) row_of[rows[i]] = static_cast<int>(i);
  const int label = 260, plot = 640, row = 18;
  const int h = row * static_cast<int>(rows.size()) + 24;
  std::string s = "<svg width=\"" + std::to_string(label + plot + 20) + "\" height=\"" + std::to_string(h) +
                  "\" role=\"img\">";
  for (std::size_t i = 0; i < rows.size(); ++i)
    s += "<text x=\"" + std::to_string(label - 6) + "\" y=\"" +
         std::to_string(static_cast<int>(i) * row + 13) + "\" text-anchor=\"end\">" + Escape(rows[i]) +
         "</text><line x1=\"" + std::to_string(label) + "\" x2=\"" + std::to_string(label + plot) +
         "\" y1=\"" + std::to_string(static_cast<int>(i) * row + 9) + "\" y2=\"" +
         std::to_string(static_cast<int>(i) * row + 9) + "\" stroke=\"#eee\"/>";
  for (const ViewingEvent& e : events) {
    if (e.type != EventKind::kFixation || e.object.empty()) continue;
    const auto it = row_of.find(e.object);
    if (it == row_of.end()) continue;
    const double x0 = ToSeconds(e.start - start) / duration_s * plot;
    const double w = std::max(1.0, e.duration_s() / duration_s * plot);
    s += "<rect x=\"" + Cell(label + x0, 1) + "\" y=\"" + std::to_string(it->second * row + 2) +
         "\" width=\"" + Cell(w, 1) + "\" height=\"" + std::to_string(row - 4) + "\" fill=\"#440154\"/>";
  }
  for (int k = 0; k <= 10; ++k)
    s += "<text x=\"" + std::to_string(label + plot * k / 10) + "\" y=\"" + std::to_string(h - 4) +
         "\" text-anchor=\"middle\">" + Cell(duration_s * k / 10, 0) + (k == 10 ? " s" : "") + "</text>";
  return s + "</svg>";
}

}  // namespace regard::studies::internal
