// A mobile eye tracker's scene camera video and each frame's time on the recording's clock — the
// clock its gaze samples are on, so that a frame's head pose meets the gaze of the same instant.
//
// Where the frame times come from, by recording layout (`FindSceneVideo` recognizes each by its
// files):
//  - Pupil Core (a recording folder or a Pupil Player export): `world.mp4` and
//    `world_timestamps.npy` (float64 seconds on Pupil's clock, one per frame);
//  - Pupil Invisible / Neon as recorded on the phone: `PI world v1 ps1.mp4` (Invisible) or
//    `Neon Scene Camera v1 ps1.mp4` (Neon) with the `.time` file of the same name (uint64
//    nanoseconds since the Unix epoch, little-endian, one per frame);
//  - Pupil Cloud's export (a timeseries folder): its one `.mp4` and `world_timestamps.csv`
//    (`timestamp [ns]`);
//  - Tobii Pro Glasses 3: `scenevideo.mp4`, whose own timestamps are the recording's seconds (those
//    of gazedata.gz);
//  - Tobii Pro Glasses 2: `segments/<n>/fullstream.mp4` (or a folder that holds it) on the data
//    clock of its `livedata.json(.gz)` through the video sync lines ({"ts": µs, "vts": µs}), a
//    straight line fitted through them (so that a clock drift is followed);
//  - a video file alone: its own timestamps, from 0.
// Frames are decoded through OpenCV's videoio (FFmpeg) one at a time, so that an hour's video is never
// held in memory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/core/time.h"
#include "regard/tracking/markers.h"

namespace regard::tracking {

enum class SceneVideoLayout : std::uint8_t {
  kPupilCore,
  kPupilInvisible,
  kPupilNeon,
  kPupilCloud,
  kTobiiGlasses2,
  kTobiiGlasses3,
  kVideoOnly,
};
const char* ToString(SceneVideoLayout layout);

// Video time to the recording's clock: clock = clock_at_zero + video_time · (1 + drift), where
// frame times come from the video's own timestamps.
struct VideoClock {
  Timestamp clock_at_zero = 0;
  double drift = 0;
  Timestamp ClockOf(Timestamp video_time) const;
};

struct SceneVideo {
  std::filesystem::path video;
  SceneVideoLayout layout = SceneVideoLayout::kVideoOnly;
  std::string times_file;  // the file the frame times come from ("" where the video's own)
  // One time per frame on the recording's clock, where the layout has a timestamps file; empty
  // where the frames' own timestamps are used, through `clock`.
  std::vector<Timestamp> frame_times;
  VideoClock clock;
  // The scene camera's intrinsics where the recording carries them (Pupil Core's world.intrinsics,
  // Tobii Glasses 3's recording.g3; camera.h reads both); "" where it does not.
  std::string intrinsics_file;
};

// The scene video of the recording at `path`: a recording folder (or export folder) of one of the
// layouts above, or a video file. Errors name what is missing or malformed: a timestamps file that
// is truncated, not increasing, of the wrong type, or a folder with no scene video.
Result<SceneVideo> FindSceneVideo(const std::filesystem::path& path);

// The Tobii Pro Glasses 2 video clock from a livedata.json(.gz)'s sync lines: a least-squares line
// through (vts, ts); errors where the file has none, or a line is malformed (file and line named).
Result<VideoClock> ReadGlasses2VideoClock(const std::filesystem::path& livedata);

// One decoded frame: its place in the video, its time on the recording's clock and its grey image
// (valid until the next call to Next).
struct VideoFrame {
  std::size_t index = 0;
  Timestamp time = 0;
  GrayImage image;
};

// The scene video's frames in order, decoded one at a time.
class SceneVideoReader {
 public:
  static Result<SceneVideoReader> Open(const SceneVideo& video);
  SceneVideoReader(SceneVideoReader&&) noexcept;
  SceneVideoReader& operator=(SceneVideoReader&&) noexcept;
  ~SceneVideoReader();

  // The next frame; false at the end of the video. An error where the video has more frames than
  // its timestamps file has times, or a frame cannot be decoded.
  Result<bool> Next(VideoFrame* frame);

  int width() const;
  int height() const;
  double frames_per_second() const;  // as the container says
  // Frames in the video: the timestamps file's count, else the container's estimate (0 unknown).
  std::size_t frame_count() const;

 private:
  struct State;
  explicit SceneVideoReader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace regard::tracking
