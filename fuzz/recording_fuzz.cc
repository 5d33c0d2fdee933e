// Every tracker-log reader on arbitrary bytes: the first byte picks the format (or detection from
// the content), the rest is the file. A reader returns a recording or an error, never crashes.
#include <cstdint>
#include <string>
#include <string_view>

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
  if (r.ok()) (void)regard::ingest::MeasureQuality(*r);
  return 0;
}
