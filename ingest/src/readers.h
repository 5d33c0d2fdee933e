// Internal: the reader table and the shared loop over delimited rows.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "regard/ingest/ingest.h"
#include "regard/ingest/line_reader.h"
#include "text.h"

namespace regard::ingest::detail {

struct ReadContext {
  const IngestOptions& options;
  std::filesystem::path path;     // the file being read; empty for memory input (no companions)
  std::vector<Timestamp> pauses;  // times at which the file starts a new recording block
};

using ReadFn = Status (*)(LineReader& in, ReadContext& ctx, Recording* out);
using SniffFn = bool (*)(std::string_view head);  // the first bytes of the (decompressed) file

struct Reader {
  const char* name;
  const char* description;
  SniffFn sniff;  // nullptr: never detected, only chosen by name
  ReadFn read;
};
const std::vector<Reader>& Readers();

Status ReadPupilCore(LineReader& in, ReadContext& ctx, Recording* out);
Status ReadPupilCloud(LineReader& in, ReadContext& ctx, Recording* out);
Status ReadTobiiG2(LineReader& in, ReadContext& ctx, Recording* out);
Status ReadTobiiG3(LineReader& in, ReadContext& ctx, Recording* out);
Status ReadSranipal(LineReader& in, ReadContext& ctx, Recording* out);
Status ReadPico(LineReader& in, ReadContext& ctx, Recording* out);
Status ReadEyeLink(LineReader& in, ReadContext& ctx, Recording* out);
Status ReadDelimited(LineReader& in, ReadContext& ctx, Recording* out);

// The first line of `head` (without its ending).
std::string_view FirstLine(std::string_view head);

// Reserves sample memory for the input's expected size, so the columns grow once instead of by
// doubling (first touches of fresh pages dominate reading time). `bytes_per_sample` is a typical
// line length of the format, on the short side.
inline void ReserveSamples(const LineReader& in, std::int64_t bytes_per_sample, Recording* out) {
  if (in.size_hint() > 0) out->samples.Reserve(static_cast<std::size_t>(in.size_hint() / bytes_per_sample));
}

// At the end of the input: a read error (a truncated gzip stream) stops the read under kError;
// under kSkip the rows read before it are kept and the error becomes a warning.
inline Status FinishInput(const LineReader& in, const IngestOptions& options, RecordingInfo* info) {
  if (in.status().ok()) return OkStatus();
  if (options.on_malformed == MalformedRowPolicy::kSkip) {
    info->warnings.push_back(in.status().message() + "; kept the rows read before it");
    return OkStatus();
  }
  return Status(in.status().code(),
                in.status().message() + " (use " + options.skip_advice + " to keep the rows read before it)");
}

// Reads the header line of a delimited file into *columns, calls `header(columns) -> Status` (which
// looks up and requires its columns), then calls `row(fields, line_number) -> std::string` for each
// non-empty row; a non-empty return is the
// problem with that row ("column 'x': expected a number, got 'y'"), handled by the malformed-row
// policy. Rows whose field count differs from the header's are malformed too.
template <class HeaderFn, class RowFn>
Status ForEachRow(LineReader& in, char delim, const IngestOptions& options, const std::string& what,
                  Columns* columns, RecordingInfo* info, HeaderFn&& header, RowFn&& row) {
  std::string_view line;
  std::vector<std::string_view> fields;
  if (!in.Next(&line)) {
    REGARD_RETURN_IF_ERROR(in.status());
    return ParseError(in.name() + ": the file is empty (expected " + what + ")");
  }
  if (line.size() >= 3 && static_cast<unsigned char>(line[0]) == 0xEF) line.remove_prefix(3);  // UTF-8 BOM
  SplitFields(line, delim, &fields);
  *columns = Columns(fields);
  REGARD_RETURN_IF_ERROR(header(*columns));
  MalformedRows bad(options, in.name());
  std::int64_t rows = 0;
  while (in.Next(&line)) {
    if (Trim(line).empty()) continue;
    SplitFields(line, delim, &fields);
    std::string problem;
    if (fields.size() != columns->size()) {
      problem = "expected " + std::to_string(columns->size()) + " fields as in the header, got " +
                std::to_string(fields.size());
      if (in.last_line_unterminated()) problem = "the last line is cut off: " + problem;
    } else {
      problem = row(fields, in.line_number());
    }
    if (!problem.empty()) {
      REGARD_RETURN_IF_ERROR(bad.Report(in.line_number(), problem));
    } else {
      ++rows;
    }
  }
  REGARD_RETURN_IF_ERROR(FinishInput(in, options, info));
  bad.Finish(info);
  if (rows == 0 && bad.skipped() == 0)
    return ParseError(in.name() + ": the file has a header but no data rows (expected " + what + ")");
  return OkStatus();
}

// Columns that a reader cannot work without: an error naming the first one absent.
Status RequireColumns(const Columns& columns, const std::string& file,
                      std::initializer_list<std::string_view> names, const std::string& what);

// Marks samples inside [start, end] of each blink event as kBlink (for valid eyes and combined).
void MarkBlinks(const std::vector<VendorEvent>& events, GazeSamples* samples);

}  // namespace regard::ingest::detail
