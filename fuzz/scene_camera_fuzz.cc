// The scene camera's files from a recording (tracking/scene_video.h, camera.h) on arbitrary bytes:
// the first byte picks the file, the rest is its content —
//   0: Pupil Core's world_timestamps.npy   1: Pupil Invisible's "PI world v1 ps1.time"
//   2: Pupil Cloud's world_timestamps.csv  3: Tobii Glasses 2's livedata.json (its video sync lines)
//   4: an intrinsics file (regard's YAML, Pupil's msgpack world.intrinsics, Tobii's recording.g3)
// The videos beside them are empty files: finding the layout and reading the times never opens them.
#include <cstdint>
#include <filesystem>

#include "common.h"
#include "regard/tracking/camera.h"
#include "regard/tracking/scene_video.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  if (size == 0) return 0;
  const int kind = data[0] % 5;
  ++data, --size;
  if (kind == 4) {
    (void)regard::tracking::ReadCameraIntrinsics(
        regard::fuzz::WriteInput("camera.file", data, size).string());
    return 0;
  }
  static const char* kVideo[] = {"world.mp4", "PI world v1 ps1.mp4", "export.mp4", "fullstream.mp4"};
  static const char* kTimes[] = {"world_timestamps.npy", "PI world v1 ps1.time", "world_timestamps.csv",
                                 "livedata.json"};
  const fs::path dir = regard::fuzz::Scratch() / ("layout" + std::to_string(kind));
  fs::create_directories(dir);
  if (!fs::exists(dir / kVideo[kind]))
    regard::fuzz::WriteInput("layout" + std::to_string(kind) + "/" + kVideo[kind], data, 0);
  regard::fuzz::WriteInput("layout" + std::to_string(kind) + "/" + kTimes[kind], data, size);
  (void)regard::tracking::FindSceneVideo(dir);
  return 0;
}
