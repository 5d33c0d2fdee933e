#include "regard/tracking/scene_video.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "npy.h"
#include "regard/core/files.h"
#include "regard/ingest/line_reader.h"

namespace regard::tracking {

namespace fs = std::filesystem;

const char* ToString(SceneVideoLayout layout) {
  switch (layout) {
    case SceneVideoLayout::kPupilCore:
      return "Pupil Core";
    case SceneVideoLayout::kPupilInvisible:
      return "Pupil Invisible";
    case SceneVideoLayout::kPupilNeon:
      return "Pupil Neon";
    case SceneVideoLayout::kPupilCloud:
      return "Pupil Cloud export";
    case SceneVideoLayout::kTobiiGlasses2:
      return "Tobii Pro Glasses 2";
    case SceneVideoLayout::kTobiiGlasses3:
      return "Tobii Pro Glasses 3";
    case SceneVideoLayout::kVideoOnly:
      return "video";
  }
  return "?";
}

Timestamp VideoClock::ClockOf(Timestamp video_time) const {
  return clock_at_zero + video_time +
         static_cast<Timestamp>(std::llround(static_cast<double>(video_time) * drift));
}

namespace {

// Frame times must increase: the first that does not is named with its index.
Status CheckIncreasing(const std::vector<Timestamp>& t, const std::string& file) {
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] <= t[i - 1])
      return ParseError(file + ": frame " + std::to_string(i) + "'s time is not after frame " +
                        std::to_string(i - 1) + "'s (" + std::to_string(t[i]) + " ns after " +
                        std::to_string(t[i - 1]) + " ns): the frame times must increase");
  return OkStatus();
}

Result<std::vector<Timestamp>> ReadNpySeconds(const fs::path& path) {
  REGARD_ASSIGN_OR_RETURN(std::string bytes, ReadWholeFile(path));
  REGARD_ASSIGN_OR_RETURN(std::vector<double> s, internal::ParseNpy(bytes, path.string()));
  std::vector<Timestamp> t(s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!ToTimestamp(s[i], 1e9, &t[i]))
      return ParseError(path.string() + ": frame " + std::to_string(i) + "'s time " + std::to_string(s[i]) +
                        " s is not a time");
  REGARD_RETURN_IF_ERROR(CheckIncreasing(t, path.string()));
  return t;
}

// Pupil Invisible / Neon .time files: uint64 nanoseconds, little-endian.
Result<std::vector<Timestamp>> ReadTimeFile(const fs::path& path) {
  REGARD_ASSIGN_OR_RETURN(std::string bytes, ReadWholeFile(path));
  if (bytes.size() % 8 != 0)
    return ParseError(path.string() + ": " + std::to_string(bytes.size()) +
                      " bytes, not a whole number of 8-byte times (the file is cut off?)");
  std::vector<Timestamp> t(bytes.size() / 8);
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::uint64_t v;
    std::memcpy(&v, bytes.data() + 8 * i, 8);
    if (v > static_cast<std::uint64_t>(kMaxTimeNs))
      return ParseError(path.string() + ": frame " + std::to_string(i) + "'s time " + std::to_string(v) +
                        " ns is not a time");
    t[i] = static_cast<Timestamp>(v);
  }
  REGARD_RETURN_IF_ERROR(CheckIncreasing(t, path.string()));
  return t;
}

// Pupil Cloud's world_timestamps.csv: the column `timestamp [ns]`.
Result<std::vector<Timestamp>> ReadCloudTimestamps(const fs::path& path) {
  REGARD_ASSIGN_OR_RETURN(ingest::LineReader in, ingest::LineReader::Open(path));
  std::string_view line;
  if (!in.Next(&line)) return ParseError(path.string() + ": empty (expected a header with 'timestamp [ns]')");
  std::size_t column = 0, at = 0;
  bool found = false;
  for (std::size_t c = 0;; ++c) {
    const std::size_t end = std::min(line.find(',', at), line.size());
    if (line.substr(at, end - at) == "timestamp [ns]") column = c, found = true;
    if (end == line.size()) break;
    at = end + 1;
  }
  if (!found) return ParseError(path.string() + ":1: no column 'timestamp [ns]'");
  std::vector<Timestamp> t;
  while (in.Next(&line)) {
    if (line.empty()) continue;
    std::size_t from = 0;
    for (std::size_t c = 0; c < column && from != std::string_view::npos; ++c) {
      from = line.find(',', from);
      if (from != std::string_view::npos) ++from;
    }
    const std::string where = path.string() + ":" + std::to_string(in.line_number()) + ": ";
    if (from == std::string_view::npos) return ParseError(where + "the row has no 'timestamp [ns]' column");
    const std::size_t to = std::min(line.find(',', from), line.size());
    Timestamp v = 0;
    const auto [end, ec] = std::from_chars(line.data() + from, line.data() + to, v);
    if (ec != std::errc() || end != line.data() + to || v < 0)
      return ParseError(where + "timestamp [ns]: expected a whole number of nanoseconds, got '" +
                        Excerpt(line.substr(from, to - from)) + "'");
    t.push_back(v);
  }
  REGARD_RETURN_IF_ERROR(in.status());
  REGARD_RETURN_IF_ERROR(CheckIncreasing(t, path.string()));
  return t;
}

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// The one file in `dir` whose name ends with `suffix`, or "" (none, or several).
fs::path OnlyFileEndingWith(const fs::path& dir, const std::string& suffix, std::size_t* count) {
  fs::path found;
  *count = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 && e.is_regular_file(ec))
      found = e.path(), ++*count;
  }
  return *count == 1 ? found : fs::path();
}

Result<SceneVideo> WithTimes(SceneVideo v, const fs::path& times,
                             Result<std::vector<Timestamp>> (*read)(const fs::path&)) {
  REGARD_ASSIGN_OR_RETURN(v.frame_times, read(times));
  v.times_file = times.string();
  if (v.frame_times.empty()) return ParseError(times.string() + ": no frame times");
  return v;
}

// The folder's scene video; `*recognized` is set where a layout's video is there (so that its
// errors are the recording's, not "no scene video").
Result<SceneVideo> FindInFolder(const fs::path& dir, bool* recognized) {
  SceneVideo v;
  *recognized = true;
  if (IsFile(dir / "world.mp4") && IsFile(dir / "world_timestamps.npy")) {
    v.video = dir / "world.mp4", v.layout = SceneVideoLayout::kPupilCore;
    if (IsFile(dir / "world.intrinsics")) v.intrinsics_file = (dir / "world.intrinsics").string();
    return WithTimes(std::move(v), dir / "world_timestamps.npy", ReadNpySeconds);
  }
  for (const auto& [name, layout] : {std::pair{"PI world v1 ps1", SceneVideoLayout::kPupilInvisible},
                                     std::pair{"Neon Scene Camera v1 ps1", SceneVideoLayout::kPupilNeon}}) {
    if (IsFile(dir / (std::string(name) + ".mp4"))) {
      v.video = dir / (std::string(name) + ".mp4"), v.layout = layout;
      const fs::path times = dir / (std::string(name) + ".time");
      if (!IsFile(times))
        return NotFound(times.string() + ": missing (the frame times of " + v.video.string() + ")");
      return WithTimes(std::move(v), times, ReadTimeFile);
    }
  }
  if (IsFile(dir / "world_timestamps.csv")) {
    std::size_t n = 0;
    v.video = OnlyFileEndingWith(dir, ".mp4", &n), v.layout = SceneVideoLayout::kPupilCloud;
    if (v.video.empty())
      return NotFound(dir.string() + ": a Pupil Cloud export with " + std::to_string(n) +
                      " .mp4 files (expected its one scene video)");
    return WithTimes(std::move(v), dir / "world_timestamps.csv", ReadCloudTimestamps);
  }
  if (IsFile(dir / "scenevideo.mp4")) {
    v.video = dir / "scenevideo.mp4", v.layout = SceneVideoLayout::kTobiiGlasses3;
    if (IsFile(dir / "recording.g3")) v.intrinsics_file = (dir / "recording.g3").string();
    return v;  // gazedata.gz's seconds are the video's
  }
  // Tobii Pro Glasses 2: the segment folder, or the recording folder with segments/1.
  for (const fs::path& seg : {dir, dir / "segments" / "1"}) {
    if (!IsFile(seg / "fullstream.mp4")) continue;
    v.video = seg / "fullstream.mp4", v.layout = SceneVideoLayout::kTobiiGlasses2;
    const fs::path live = IsFile(seg / "livedata.json.gz") ? seg / "livedata.json.gz" : seg / "livedata.json";
    if (!IsFile(live))
      return NotFound(live.string() + ": missing (its sync lines put the video on the data clock)");
    REGARD_ASSIGN_OR_RETURN(v.clock, ReadGlasses2VideoClock(live));
    v.times_file = live.string();
    return v;
  }
  *recognized = false;
  return NotFound(
      dir.string() +
      ": no scene video found (expected world.mp4 with world_timestamps.npy (Pupil Core), 'PI world v1 "
      "ps1.mp4' or 'Neon Scene Camera v1 ps1.mp4' with its .time (Pupil Invisible, Neon), an .mp4 with "
      "world_timestamps.csv (Pupil Cloud), scenevideo.mp4 (Tobii Glasses 3) or segments/1/fullstream.mp4 "
      "(Tobii Glasses 2))");
}

}  // namespace

Result<VideoClock> ReadGlasses2VideoClock(const fs::path& livedata) {
  REGARD_ASSIGN_OR_RETURN(ingest::LineReader in, ingest::LineReader::Open(livedata));
  std::string_view line;
  // Least squares of ts on vts, about the means (µs values reach 10^12, so sums are centred).
  std::vector<std::pair<double, double>> sync;  // (vts, ts) µs
  while (in.Next(&line)) {
    if (line.find("\"vts\"") == std::string_view::npos) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    const std::string where = livedata.string() + ":" + std::to_string(in.line_number()) + ": ";
    if (j.is_discarded() || !j.is_object()) return ParseError(where + "not a JSON object: " + Excerpt(line));
    if (!j.contains("ts") || !j["ts"].is_number() || !j["vts"].is_number())
      return ParseError(where + "a video sync line needs the numbers 'ts' and 'vts' (µs): " + Excerpt(line));
    if (j.value("s", 0) != 0) continue;  // a sync the glasses marked as failed
    sync.emplace_back(j["vts"].get<double>(), j["ts"].get<double>());
  }
  REGARD_RETURN_IF_ERROR(in.status());
  if (sync.empty())
    return ParseError(livedata.string() +
                      ": no video sync line ({\"ts\": µs, \"vts\": µs}) to put the video on the data clock");
  double mv = 0, mt = 0;
  for (const auto& [v, t] : sync) mv += v, mt += t;
  mv /= static_cast<double>(sync.size()), mt /= static_cast<double>(sync.size());
  double svv = 0, svt = 0;
  for (const auto& [v, t] : sync) svv += (v - mv) * (v - mv), svt += (v - mv) * (t - mt);
  const double slope = svv > 0 ? svt / svv : 1.0;
  VideoClock clock;
  clock.drift = slope - 1;
  clock.clock_at_zero = FromMicroseconds(mt - slope * mv);
  return clock;
}

Result<SceneVideo> FindSceneVideo(const fs::path& path) {
  std::error_code ec;
  bool recognized = false;
  if (fs::is_directory(path, ec)) return FindInFolder(path, &recognized);
  REGARD_RETURN_IF_ERROR(CheckRegularFile(path));
  // A video named inside a recording folder keeps that folder's frame times (and its errors).
  auto in_folder = FindInFolder(path.parent_path().empty() ? "." : path.parent_path(), &recognized);
  if (recognized && (!in_folder.ok() || fs::equivalent(in_folder->video, path, ec))) return in_folder;
  SceneVideo v;
  v.video = path;
  return v;
}

}  // namespace regard::tracking
