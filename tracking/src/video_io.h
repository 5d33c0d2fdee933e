// Video files, behind an interface that lives in a module of its own (libregard_video_io.so, loaded
// on first use, see regard/core/module.h): OpenCV's videoio and FFmpeg's ~230 shared libraries then
// load only in a process that reads or writes a video, instead of adding ~0.2 s to every start of
// `regard`. Frames cross as cv::Mat (OpenCV's core is in the program itself); internal to tracking/.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "regard/core/status.h"

namespace regard::tracking::internal {

// A video being decoded, one frame at a time.
class VideoSource {
 public:
  virtual ~VideoSource() = default;
  virtual int width() const = 0;  // pixels (≤ 0: the container gives none)
  virtual int height() const = 0;
  virtual double frames_per_second() const = 0;  // as the container says (0: unknown)
  virtual double frame_count() const = 0;        // as the container says (may be 0, NaN, or wrong)
  // The next frame (8-bit BGR or grey); false at the end.
  virtual bool Read(cv::Mat* frame) = 0;
  virtual double position_ms() const = 0;  // the last frame's time in the video
};

// A video being encoded: frames of the size it was opened with (8-bit BGR, or grey).
class VideoSink {
 public:
  virtual ~VideoSink() = default;
  virtual void Write(const cv::Mat& frame) = 0;
  virtual void Close() = 0;  // finishes the file
};

class VideoIo {
 public:
  virtual ~VideoIo() = default;
  // Null where FFmpeg cannot open it.
  virtual std::unique_ptr<VideoSource> OpenRead(const std::string& path) = 0;
  virtual std::unique_ptr<VideoSink> OpenWrite(const std::string& path, int fourcc, double fps, int width,
                                               int height, bool colour) = 0;
};

// The module: where REGARD_VIDEO_IO says, next to the running program, or where the build put it.
Result<VideoIo*> VideoIoModule();

// A new video at `path`, its codec from the name: .mkv lossless FFV1, .mp4 MPEG-4 part 2, .avi
// Motion JPEG (any other extension is an error); colour (BGR) or grey frames.
Result<std::unique_ptr<VideoSink>> CreateVideo(const std::string& path, double fps, int width, int height,
                                               bool colour);

}  // namespace regard::tracking::internal

// The module's one entry point.
extern "C" regard::tracking::internal::VideoIo* regard_video_io();
