// The events.tsv reader (regard's own event files, which users edit and share) on arbitrary bytes.
#include <cstdint>

#include "common.h"
#include "regard/core/events_tsv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = regard::fuzz::WriteInput("events.tsv", data, size);
  (void)regard::ReadEventsTsv(path);
  return 0;
}
