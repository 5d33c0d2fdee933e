// Reading tracker logs into the canonical Recording (core/recording.h).
//
//   regard::ingest::IngestOptions options;          // defaults: detect the format, fail on bad rows
//   auto rec = regard::ingest::ReadRecording("gaze_positions.csv", options);
//   if (!rec.ok()) { std::cerr << rec.status().ToString(); }
//
// Formats (see ListFormats() and docs/formats.md): pupil-core, pupil-cloud, tobii-g2, tobii-g3,
// sranipal, pico, eyelink-asc, delimited (generic CSV/TSV with a YAML column mapping).
// Every file may be gzip-compressed; it is streamed, never read whole.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "regard/core/recording.h"
#include "regard/core/status.h"
#include "regard/ingest/checks.h"

namespace regard::ingest {

// What to do with a row that cannot be parsed (wrong field count, a non-number in a number column,
// a cut-off last line).
enum class MalformedRowPolicy {
  kError,  // stop with an error that names the file, line and column (default)
  kSkip,   // drop the row, count it, and report the first few in RecordingInfo::warnings
};

struct IngestOptions {
  // Reader name (see ListFormats()); empty: detect from the file's content.
  std::string format;
  // YAML column mapping for the "delimited" format (docs/formats.md; example:
  // bench/data/andersson2017.format.yaml). Setting it implies format "delimited".
  std::filesystem::path mapping_file;

  MalformedRowPolicy on_malformed = MalformedRowPolicy::kError;
  // How an error's advice names the skip policy: the command line's option by default; a study
  // run names its study-file key instead.
  std::string skip_advice = "--on-malformed skip";
  // Timestamp checks and their repair policies (checks.h).
  TimestampCheckOptions timestamps;

  // Samples whose vendor confidence is below this are marked kLowConfidence (Pupil Core; Pupil
  // Player's own default is 0.6). Range [0, 1].
  double min_confidence = 0.6;
  // Eyelid openness below this marks an eye kClosed (SRanipal, Pico). Range [0, 1]. Default 0.1.
  double closed_openness = 0.1;
  // Screen geometry for pixel -> direction where the file does not carry it (EyeLink ASC, a
  // delimited mapping without `screen:`). Without it, EyeLink files use the tracker's own angular
  // resolution (RES) where they have it; other screen recordings keep pixels only.
  std::optional<ScreenGeometry> screen;
  // Read the vendor's companion files beside the gaze file (Pupil fixations.csv, blinks.csv;
  // Pupil Cloud blinks.csv, imu.csv; Tobii Glasses 3 imudata.gz) when present.
  bool read_companions = true;
  // Called now and then while the main file is read (every 65,536 lines), with the bytes read so
  // far and the file's expected size (its size, or an estimate for gzip; see LineReader::size_hint),
  // for a command's progress line. Unset: nothing is called.
  std::function<void(std::int64_t bytes_read, std::int64_t bytes_expected)> progress;

  // Empty if the options are usable; otherwise "field: rule" for the first broken rule.
  std::string Check() const;
};

struct FormatInfo {
  std::string name;
  std::string description;
};
// The readers regard has, in detection order.
const std::vector<FormatInfo>& ListFormats();

// A recording file, or a vendor's export folder: for a folder, the gaze file inside it
// (gaze_positions.csv, gaze.csv, gazedata[.gz], livedata.json[.gz], segments/1/livedata.json[.gz],
// or a single *.asc[.gz]); an error listing what was looked for when there is none.
Result<std::filesystem::path> ResolveRecordingPath(const std::filesystem::path& path);

// The reader that matches the file's first bytes, or an error that says what the file looks like.
Result<std::string> DetectFormat(const std::filesystem::path& path);

// Reads one recording. Errors name the file, the line (or JSON line and key) and what was expected.
Result<Recording> ReadRecording(const std::filesystem::path& path, const IngestOptions& options = {});

// Reads a recording held in memory (no companion files); `name` stands for the file in messages.
Result<Recording> ReadRecordingFromMemory(std::string_view data, const std::string& name,
                                          const IngestOptions& options = {});

}  // namespace regard::ingest
