// Every tracker-log reader on arbitrary bytes: the first byte picks the format (or detection from
// the content), the rest is the file. A reader returns a recording or an error, never crashes; what
// it reads goes through the quality measures and one detector (the second byte picks which).
#include <cstdint>
#include <string>
#include <string_view>

#include "regard/fixations/detect.h"
#include "regard/ingest/ingest.h"
#include "regard/ingest/quality.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const auto formats = regard::ingest::ListFormats();
  regard::ingest::IngestOptions o;
  const std::size_t pick = data[0] % (formats.size() + 1);
  if (pick < formats.size()) o.format = formats[pick].name;
  if (o.format == "delimited") o.mapping_file = REGARD_SOURCE_DIR "/bench/data/andersson2017.format.yaml";
  o.on_malformed = (data[0] & 0x80) ? regard::ingest::MalformedRowPolicy::kSkip : regard::ingest::MalformedRowPolicy::kError;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  auto r = regard::ingest::ReadRecordingFromMemory(text, "input", o);
  if (!r.ok()) return 0;
  (void)regard::ingest::MeasureQuality(*r);
  static const char* presets[] = {"tobii-ivt", "salvucci", "pupil-3d", "ivdt", "remodnav", "nh2010",
                                  "adaptive-static", "adaptive-moving"};
  const std::size_t which = size > 1 ? data[1] % (sizeof presets / sizeof *presets) : 0;
  auto config = regard::fixations::MakeDetectorConfig("", presets[which], {});
  if (config.ok()) (void)regard::fixations::Detect(*r, *config);
  return 0;
}
