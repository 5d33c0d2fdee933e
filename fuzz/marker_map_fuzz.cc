// The marker map file (tracking/marker_map.h: a YAML list of markers that users write by hand) on
// arbitrary bytes.
#include <cstdint>

#include "common.h"
#include "regard/tracking/marker_map.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = regard::fuzz::WriteInput("markers.yaml", data, size);
  (void)regard::tracking::ReadMarkerMap(path);
  return 0;
}
