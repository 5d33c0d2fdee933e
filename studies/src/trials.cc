#include "regard/studies/trials.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "regard/ingest/line_reader.h"

namespace regard::studies {
namespace {

std::vector<std::string> Cells(std::string_view line) {
  std::vector<std::string> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = line.find(',', b);
    std::string c(line.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
    while (!c.empty() && (c.back() == ' ' || c.back() == '\r')) c.pop_back();
    c.erase(0, c.find_first_not_of(' ') == std::string::npos ? c.size() : c.find_first_not_of(' '));
    if (c.size() >= 2 && c.front() == '"' && c.back() == '"') c = c.substr(1, c.size() - 2);
    out.push_back(std::move(c));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  return out;
}

}  // namespace

Result<std::vector<TrialRow>> ReadTrialsTable(const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(ingest::LineReader in, ingest::LineReader::Open(path));
  std::string_view line;
  const std::string columns = "participant, trial, start_s, end_s and optionally condition";
  if (!in.Next(&line)) {
    REGARD_RETURN_IF_ERROR(in.status());
    return ParseError(path + ": empty (expected a header with the columns " + columns + ")");
  }
  const std::vector<std::string> header = Cells(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col.emplace(header[i], i);
  for (const char* c : {"participant", "trial", "start_s", "end_s"})
    if (!col.count(c))
      return ParseError(path + ":1: no column '" + c + "' (a trials table has the columns " + columns + ")");
  const bool has_condition = col.count("condition") > 0;
  std::vector<TrialRow> rows;
  std::set<std::pair<std::string, std::string>> seen;
  while (in.Next(&line)) {
    const int no = static_cast<int>(in.line_number());
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = Cells(line);
    const std::string where = path + ":" + std::to_string(no) + ": ";
    if (cells.size() != header.size())
      return ParseError(where + "expected " + std::to_string(header.size()) + " fields, as the header has, got " +
                        std::to_string(cells.size()));
    TrialRow r;
    r.line = no;
    r.participant = cells[col["participant"]];
    r.trial = cells[col["trial"]];
    if (has_condition) r.condition = cells[col["condition"]];
    if (r.participant.empty() || r.trial.empty())
      return ParseError(where + "every row names its participant and trial");
    for (auto [name, out] : {std::pair<const char*, double*>{"start_s", &r.start_s}, {"end_s", &r.end_s}}) {
      const std::string& c = cells[col[name]];
      char* end = nullptr;
      *out = std::strtod(c.c_str(), &end);
      if (c.empty() || *end != '\0' || !std::isfinite(*out))
        return ParseError(where + "column '" + name + "': expected seconds, got '" + c + "'");
    }
    if (!(r.end_s > r.start_s)) return ParseError(where + "end_s must be after start_s");
    if (!seen.emplace(r.participant, r.trial).second)
      return ParseError(where + "participant '" + r.participant + "' has trial '" + r.trial + "' twice");
    rows.push_back(std::move(r));
  }
  REGARD_RETURN_IF_ERROR(in.status());
  return rows;
}

Result<std::vector<Segment>> SegmentRecording(const Recording& rec, const TrialSource& s) {
  const std::vector<Timestamp>& times = rec.samples.time();
  const Timestamp first = times.empty() ? 0 : times.front();
  const Timestamp last = times.empty() ? 0 : times.back() + 1;  // the end of the recording: past its last sample
  std::vector<Segment> out;
  std::string from;
  switch (s.kind) {
    case TrialSource::Kind::kNone:
      return out;
    case TrialSource::Kind::kMarkers: {
      REGARD_ASSIGN_OR_RETURN(out, SegmentsFromMarkers(rec.markers, s.markers, last));
      if (out.empty())
        return InvalidArgument("trials.markers: no marker of the recording matches the start pattern '" +
                               s.markers.start + "' (" + std::to_string(rec.markers.size()) + " markers read)");
      from = "trials.markers";
      break;
    }
    case TrialSource::Kind::kTable: {
      for (const TrialRow& r : s.rows) {
        const Timestamp base = s.recording_clock ? 0 : first;
        out.push_back({r.trial, r.condition, base + FromSeconds(r.start_s), base + FromSeconds(r.end_s)});
      }
      std::sort(out.begin(), out.end(), [](const Segment& a, const Segment& b) { return a.start < b.start; });
      from = s.table;
      break;
    }
    case TrialSource::Kind::kLabels: {
      const auto it = std::find_if(rec.labels.begin(), rec.labels.end(),
                                   [&](const SampleLabels& l) { return l.name == s.labels; });
      if (it == rec.labels.end()) {
        std::string names;
        for (const SampleLabels& l : rec.labels) names += (names.empty() ? "" : ", ") + l.name;
        return InvalidArgument("trials.labels: the recording has no label column '" + s.labels + "' (it has: " +
                               (names.empty() ? "none; a delimited mapping's labels: lists them" : names) + ")");
      }
      out = SegmentsFromLabels(*it, times, last);
      from = "trials.labels";
      break;
    }
    case TrialSource::Kind::kWindows:
      out = FixedWindows(first, last, FromSeconds(s.window_s));
      from = "trials.window_s";
      break;
  }
  if (std::string e = CheckSegments(out, first); !e.empty()) return InvalidArgument(from + ": " + e);
  return out;
}

}  // namespace regard::studies
