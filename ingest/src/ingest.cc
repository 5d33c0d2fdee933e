#include "regard/ingest/ingest.h"

#include <algorithm>
#include <numeric>

#include "readers.h"

namespace regard::ingest {

namespace detail {

std::string_view FirstLine(std::string_view head) {
  std::size_t nl = head.find('\n');
  std::string_view l = head.substr(0, nl);
  if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  if (l.size() >= 3 && static_cast<unsigned char>(l[0]) == 0xEF) l.remove_prefix(3);
  return l;
}

namespace {
bool Has(std::string_view s, std::string_view what) { return s.find(what) != std::string_view::npos; }

bool SniffPupilCore(std::string_view h) {
  auto l = FirstLine(h);
  return Has(l, "gaze_timestamp") && Has(l, "base_data");
}
bool SniffPupilCloud(std::string_view h) {
  auto l = FirstLine(h);
  return Has(l, "timestamp [ns]") && Has(l, "gaze x [px]");
}
bool SniffTobiiG2(std::string_view h) {
  auto l = FirstLine(h);
  return !l.empty() && l[0] == '{' && Has(l, "\"ts\"") && Has(h, "\"gidx\"");
}
bool SniffTobiiG3(std::string_view h) {
  auto l = FirstLine(h);
  return !l.empty() && l[0] == '{' && Has(l, "\"type\":\"gaze\"") && Has(l, "\"timestamp\"");
}
bool SniffSranipal(std::string_view h) {
  auto l = FirstLine(h);
  return Has(l, "gaze_origin_L.x(mm)") && Has(l, "eye_valid_L");
}
bool SniffPico(std::string_view h) { return Has(FirstLine(h), "Combine Eye Gaze Vector. x"); }
bool SniffEyeLink(std::string_view h) {
  return h.rfind("** ", 0) == 0 || Has(h, "\n** CONVERTED FROM") || Has(h, "\nMSG\t") || Has(h, "\nSTART\t");
}
}  // namespace

const std::vector<Reader>& Readers() {
  static const std::vector<Reader> readers = {
      {"pupil-core", "Pupil Core / Pupil Player export: gaze_positions.csv (+ fixations.csv, blinks.csv)",
       SniffPupilCore, ReadPupilCore},
      {"pupil-cloud", "Pupil Invisible / Neon, Pupil Cloud export: gaze.csv (+ blinks.csv, imu.csv)",
       SniffPupilCloud, ReadPupilCloud},
      {"tobii-g2", "Tobii Pro Glasses 2 livedata.json(.gz)", SniffTobiiG2, ReadTobiiG2},
      {"tobii-g3", "Tobii Pro Glasses 3 gazedata(.gz) (+ imudata.gz)", SniffTobiiG3, ReadTobiiG3},
      {"sranipal", "HTC Vive Pro Eye SRanipal log (semicolon-separated)", SniffSranipal, ReadSranipal},
      {"pico", "Pico Neo 3 Pro Eye Unity log (tab-separated)", SniffPico, ReadPico},
      {"eyelink-asc", "SR Research EyeLink ASC (.asc, .asc.gz)", SniffEyeLink, ReadEyeLink},
      {"delimited", "any CSV/TSV with a YAML column mapping (--mapping FILE.yaml)", nullptr, ReadDelimited},
  };
  return readers;
}

Status RequireColumns(const Columns& columns, const std::string& file,
                      std::initializer_list<std::string_view> names, const std::string& what) {
  for (std::string_view n : names)
    if (columns.Find(n) < 0)
      return ParseError(At(file, 1) + "missing column '" + std::string(n) + "' (expected the header of " +
                        what + ")");
  return OkStatus();
}

void MarkBlinks(const std::vector<VendorEvent>& events, GazeSamples* samples) {
  const TimeIndex index(samples->time());
  for (const VendorEvent& b : events) {
    if (b.kind != EventKind::kBlink) continue;
    index.ForEachIn(b.start, b.end, [&](std::size_t i) {
      for (int e = 0; e < kNumEyes; ++e) {
        const Eye eye = static_cast<Eye>(e);
        if ((b.eye != Eye::kCombined && b.eye != eye) || !samples->has(eye)) continue;
        const SampleStatus s = samples->eye(eye).status[i];
        if (s != SampleStatus::kValid && s != SampleStatus::kNotRecorded)
          samples->SetStatus(i, eye, SampleStatus::kBlink);
      }
    });
  }
}

}  // namespace detail

std::string IngestOptions::Check() const {
  if (!(min_confidence >= 0 && min_confidence <= 1)) return "min_confidence: must be in [0, 1]";
  if (!(closed_openness >= 0 && closed_openness <= 1)) return "closed_openness: must be in [0, 1]";
  if (screen && !screen->valid()) return "screen: every size and the distance must be > 0";
  if (!format.empty()) {
    bool known = false;
    for (const auto& r : detail::Readers()) known = known || format == r.name;
    if (!known) {
      std::string list;
      for (const auto& r : detail::Readers()) list += std::string(list.empty() ? "" : ", ") + r.name;
      return "format: unknown format '" + format + "' (expected one of: " + list + ")";
    }
  }
  return timestamps.Check();
}

const std::vector<FormatInfo>& ListFormats() {
  static const std::vector<FormatInfo> formats = [] {
    std::vector<FormatInfo> f;
    for (const auto& r : detail::Readers()) f.push_back({r.name, r.description});
    return f;
  }();
  return formats;
}

namespace {

constexpr std::size_t kSniffBytes = 8192;

Result<const detail::Reader*> ChooseReader(LineReader& in, const IngestOptions& options) {
  std::string name = options.format;
  if (name.empty() && !options.mapping_file.empty()) name = "delimited";
  if (!name.empty()) {
    for (const auto& r : detail::Readers())
      if (name == r.name) return &r;
    return InvalidArgument("format: unknown format '" + name + "'");
  }
  std::string_view head = in.Peek(kSniffBytes);
  REGARD_RETURN_IF_ERROR(in.status());
  if (head.empty()) return ParseError(in.name() + ": the file is empty");
  for (const auto& r : detail::Readers())
    if (r.sniff && r.sniff(head)) return &r;
  std::string first(detail::FirstLine(head).substr(0, 80));
  return Unsupported(in.name() + ": format not recognized from its content (first line: '" + first +
                     "'); name it with --format, or map its columns with --mapping FILE.yaml");
}

// Keeps the samples at `indices` (and their labels), in that order.
void SelectSamples(const std::vector<std::size_t>& indices, Recording* rec) {
  rec->samples.Select(indices);
  for (SampleLabels& l : rec->labels) {
    std::vector<std::uint32_t> codes;
    codes.reserve(indices.size());
    for (auto i : indices) codes.push_back(l.codes[i]);
    l.codes = std::move(codes);
  }
}

// Applies the timestamp checks and their policies; fills info.warnings.
Status ApplyTimestampChecks(const std::vector<Timestamp>& pauses, const TimestampCheckOptions& o,
                            Recording* rec) {
  TimestampReport rep = MeasureTimestamps(rec->samples.time(), pauses, o);
  const std::string& file = rec->info.source_file;
  auto fail = [&](const char* what, std::int64_t n, const std::vector<std::int64_t>& first) {
    std::string idx;
    for (auto i : first) idx += (idx.empty() ? "" : ", ") + std::to_string(i);
    return ParseError(file + ": " + std::to_string(n) + " " + what + " (first at sample index " + idx + ")");
  };
  if (rep.non_monotonic > 0) {
    if (o.non_monotonic == AnomalyPolicy::kError)
      return fail("timestamps step backwards", rep.non_monotonic, rep.first_non_monotonic);
    if (o.non_monotonic == AnomalyPolicy::kRepair) {
      const std::vector<Timestamp>& t = rec->samples.time();
      std::vector<std::size_t> order(t.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return t[a] < t[b]; });
      SelectSamples(order, rec);
      rec->info.warnings.push_back("repaired: " + std::to_string(rep.non_monotonic) +
                                   " backward timestamp steps, samples sorted by time");
    } else {
      rec->info.warnings.push_back(std::to_string(rep.non_monotonic) +
                                   " timestamps step backwards (kept in file order)");
    }
  }
  if (rep.duplicates > 0) {
    if (o.duplicates == AnomalyPolicy::kError)
      return fail("duplicate timestamps", rep.duplicates, rep.first_duplicates);
    if (o.duplicates == AnomalyPolicy::kRepair) {
      const std::vector<Timestamp>& t = rec->samples.time();
      std::vector<std::size_t> keep;
      keep.reserve(t.size());
      for (std::size_t i = 0; i < t.size(); ++i)
        if (i == 0 || t[i] != t[i - 1]) keep.push_back(i);
      const auto dropped = static_cast<std::int64_t>(t.size() - keep.size());
      SelectSamples(keep, rec);
      rec->info.warnings.push_back("repaired: dropped " + std::to_string(dropped) +
                                   " samples with duplicate timestamps");
    } else {
      rec->info.warnings.push_back(std::to_string(rep.duplicates) + " duplicate timestamps (kept)");
    }
  }
  if (rep.clock_jumps > 0) {
    if (o.clock_jumps == AnomalyPolicy::kError) return fail("clock jumps", rep.clock_jumps, rep.first_jumps);
    rec->info.warnings.push_back(std::to_string(rep.clock_jumps) + " clock jumps (longest step " +
                                 std::to_string(ToMilliseconds(rep.longest_step)) + " ms)");
  }
  return OkStatus();
}

Result<Recording> Read(LineReader& in, const std::filesystem::path& path, const IngestOptions& options) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument(e);
  REGARD_ASSIGN_OR_RETURN(const detail::Reader* reader, ChooseReader(in, options));
  Recording rec;
  rec.info.format = reader->name;
  rec.info.source_file = in.name();
  detail::ReadContext ctx{options, path, {}};
  REGARD_RETURN_IF_ERROR(reader->read(in, ctx, &rec));
  // A cut inside a line's last field leaves a row of the right shape (EyeLink's pupil 106 for
  // 1061.0): whatever the policy, a last line without its line end is named.
  if (in.last_line_unterminated())
    rec.info.warnings.push_back(in.name() + ":" + std::to_string(in.line_number()) +
                                ": the last line has no line end: the file may have been cut off there, "
                                "so its last values may be short");
  REGARD_RETURN_IF_ERROR(ApplyTimestampChecks(ctx.pauses, options.timestamps, &rec));
  return rec;
}

}  // namespace

Result<std::filesystem::path> ResolveRecordingPath(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return path;  // LineReader::Open and Hasher::AddFile refuse what is not a file
  static const char* kNames[] = {"gaze_positions.csv",
                                 "gaze.csv",
                                 "gazedata.gz",
                                 "gazedata",
                                 "livedata.json.gz",
                                 "livedata.json",
                                 "segments/1/livedata.json.gz",
                                 "segments/1/livedata.json"};
  for (const char* n : kNames)
    if (fs::is_regular_file(path / n, ec)) return path / n;
  std::vector<fs::path> asc;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.ends_with(".asc") || name.ends_with(".asc.gz")) asc.push_back(entry.path());
  }
  if (asc.size() == 1) return asc[0];
  std::string list;
  for (const char* n : kNames) list += std::string(list.empty() ? "" : ", ") + n;
  if (asc.size() > 1)
    return InvalidArgument(path.string() + ": a folder with " + std::to_string(asc.size()) +
                           " .asc files; name one of them");
  return NotFound(path.string() + ": a folder without a recording (looked for " + list + ", or one *.asc)");
}

Result<std::string> DetectFormat(const std::filesystem::path& path) {
  REGARD_ASSIGN_OR_RETURN(std::filesystem::path file, ResolveRecordingPath(path));
  REGARD_ASSIGN_OR_RETURN(LineReader in, LineReader::Open(file));
  IngestOptions o;
  REGARD_ASSIGN_OR_RETURN(const detail::Reader* r, ChooseReader(in, o));
  return std::string(r->name);
}

Result<Recording> ReadRecording(const std::filesystem::path& path, const IngestOptions& options) {
  REGARD_ASSIGN_OR_RETURN(std::filesystem::path file, ResolveRecordingPath(path));
  REGARD_ASSIGN_OR_RETURN(LineReader in, LineReader::Open(file));
  if (options.progress) in.SetProgress(options.progress);
  return Read(in, file, options);
}

Result<Recording> ReadRecordingFromMemory(std::string_view data, const std::string& name,
                                          const IngestOptions& options) {
  LineReader in = LineReader::FromMemory(data, name);
  return Read(in, {}, options);
}

}  // namespace regard::ingest
