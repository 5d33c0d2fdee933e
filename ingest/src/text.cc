#include "text.h"

#include <fast_float/fast_float.h>

#include <charconv>
#include <cstring>

namespace regard::ingest::detail {

void SplitFields(std::string_view line, char delim, std::vector<std::string_view>* fields) {
  fields->clear();
  const char* p = line.data();
  const char* end = p + line.size();
  for (;;) {
    if (p < end && *p == '"') {
      const char* q = p + 1;
      for (;;) {
        const char* close = static_cast<const char*>(std::memchr(q, '"', static_cast<std::size_t>(end - q)));
        if (!close) {  // unterminated quote: the rest of the line
          fields->emplace_back(p + 1, static_cast<std::size_t>(end - p - 1));
          return;
        }
        if (close + 1 < end && close[1] == '"') {
          q = close + 2;
          continue;
        }
        fields->emplace_back(p + 1, static_cast<std::size_t>(close - p - 1));
        p = close + 1;
        break;
      }
      // Skip to the delimiter after the closing quote.
      const char* d = static_cast<const char*>(std::memchr(p, delim, static_cast<std::size_t>(end - p)));
      if (!d) return;
      p = d + 1;
      continue;
    }
    const char* d = static_cast<const char*>(std::memchr(p, delim, static_cast<std::size_t>(end - p)));
    if (!d) {
      fields->emplace_back(p, static_cast<std::size_t>(end - p));
      return;
    }
    fields->emplace_back(p, static_cast<std::size_t>(d - p));
    p = d + 1;
  }
}

void SplitWhitespace(std::string_view line, std::vector<std::string_view>* fields) {
  fields->clear();
  std::size_t i = 0, n = line.size();
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t b = i;
    while (i < n && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > b) fields->push_back(line.substr(b, i - b));
  }
}

bool ParseDouble(std::string_view s, double* out) {
  const char* b = s.data();
  const char* e = b + s.size();
  while (b < e && (*b == ' ' || *b == '\t')) ++b;
  while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) --e;
  if (b < e && *b == '+') ++b;
  if (b == e) return false;
  auto r = fast_float::from_chars(b, e, *out);
  return r.ec == std::errc() && r.ptr == e;
}

bool ParseInt64(std::string_view s, std::int64_t* out) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string Quoted(std::string_view s) {
  std::string q;
  q.reserve(48);
  q.push_back('\'');
  q.append(s.substr(0, 40));
  if (s.size() > 40) q.append("…");
  q.push_back('\'');
  return q;
}

Columns::Columns(const std::vector<std::string_view>& header) {
  names_.reserve(header.size());
  for (std::string_view h : header) names_.emplace_back(Trim(h));
}

int Columns::Find(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return static_cast<int>(i);
  return -1;
}

double Row::Number(int col) {
  if (col < 0) return kNaN;
  std::string_view f = Text(col);
  if (Trim(f).empty()) return kNaN;
  double v;
  if (ParseDouble(f, &v)) return v;
  if (error_.empty()) error_ = "column '" + columns_.name(col) + "': expected a number, got " + Quoted(f);
  return kNaN;
}

double Row::Required(int col) {
  if (col >= 0 && Trim(Text(col)).empty()) {
    if (error_.empty()) error_ = "column '" + columns_.name(col) + "': expected a number, got an empty field";
    return kNaN;
  }
  return Number(col);
}

Timestamp Row::RequiredTime(int col, double ns_per_unit) {
  const double v = Required(col);
  Timestamp t = 0;
  if (!ToTimestamp(v, ns_per_unit, &t) && error_.empty())
    error_ = "column '" + columns_.name(col) + "': " + Quoted(Text(col)) +
             " is not a time (expected a finite number within about 126 years of the clock's zero)";
  return t;
}

Status MalformedRows::Report(std::int64_t line, const std::string& what) {
  std::string message = At(file_, line) + what;
  if (policy_ == MalformedRowPolicy::kError)
    return ParseError(message + " (use " + advice_ + " to drop such rows and keep the rest)");
  if (first_.size() < 3) first_.push_back(message);
  ++skipped_;
  return OkStatus();
}

void MalformedRows::Finish(RecordingInfo* info) const {
  if (skipped_ == 0) return;
  std::string w = "skipped " + std::to_string(skipped_) + " malformed row(s); first: ";
  for (std::size_t i = 0; i < first_.size(); ++i) w += (i ? " | " : "") + first_[i];
  info->warnings.push_back(w);
}

}  // namespace regard::ingest::detail
