// Internal helpers shared by the text readers: field splitting, number parsing, header lookup,
// the malformed-row policy. Not part of the public API.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "regard/core/status.h"
#include "regard/ingest/ingest.h"

namespace regard::ingest::detail {

inline std::string_view Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

// Splits `line` at `delim`. A field that starts with '"' runs to its closing quote (RFC 4180;
// the quotes are removed, doubled quotes inside are kept doubled).
void SplitFields(std::string_view line, char delim, std::vector<std::string_view>* fields);
// Splits at runs of spaces and tabs (EyeLink ASC).
void SplitWhitespace(std::string_view line, std::vector<std::string_view>* fields);

// Parses a decimal or scientific number; surrounding blanks and a leading '+' are allowed.
// Returns false for anything else, including an empty field.
bool ParseDouble(std::string_view s, double* out);
bool ParseInt64(std::string_view s, std::int64_t* out);

// A field shortened and quoted for messages: 'abc', or 'abcdef…' past 40 characters.
std::string Quoted(std::string_view s);

// Column positions by header name.
class Columns {
 public:
  Columns() = default;
  explicit Columns(const std::vector<std::string_view>& header);
  int Find(std::string_view name) const;  // -1 if absent
  std::size_t size() const { return names_.size(); }
  const std::string& name(int i) const { return names_[static_cast<std::size_t>(i)]; }

 private:
  std::vector<std::string> names_;
};

// Reads the fields of one row by column index, recording the first problem.
class Row {
 public:
  Row(const std::vector<std::string_view>& fields, const Columns& columns)
      : fields_(fields), columns_(columns) {}
  // The number in column `col`; NaN for an empty field or col < 0 (an absent optional column).
  double Number(int col);
  // The number in column `col`; an empty field is an error.
  double Required(int col);
  // The time in column `col`, in units of `ns_per_unit` nanoseconds (1e9: seconds); an empty,
  // non-finite or out-of-range time (core/time.h, kMaxTimeNs) is an error.
  Timestamp RequiredTime(int col, double ns_per_unit);
  std::string_view Text(int col) const {
    return col >= 0 && static_cast<std::size_t>(col) < fields_.size() ? fields_[static_cast<std::size_t>(col)]
                                                                      : std::string_view();
  }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  const std::vector<std::string_view>& fields_;
  const Columns& columns_;
  std::string error_;
};

// Applies IngestOptions::on_malformed to bad rows: Report() returns an error to stop with under
// kError; under kSkip it counts the row and keeps the first messages for the warning.
class MalformedRows {
 public:
  MalformedRows(const IngestOptions& options, std::string file)
      : policy_(options.on_malformed), advice_(options.skip_advice), file_(std::move(file)) {}
  // `what` says what was expected; the message becomes "file:line: what".
  Status Report(std::int64_t line, const std::string& what);
  // Adds a warning about skipped rows (if any) to `info`.
  void Finish(RecordingInfo* info) const;
  std::int64_t skipped() const { return skipped_; }

 private:
  MalformedRowPolicy policy_;
  std::string advice_;
  std::string file_;
  std::int64_t skipped_ = 0;
  std::vector<std::string> first_;
};

// "file:line: " prefix.
inline std::string At(const std::string& file, std::int64_t line) {
  return file + ":" + std::to_string(line) + ": ";
}

}  // namespace regard::ingest::detail
