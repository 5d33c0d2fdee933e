// The video module (video_io.h): OpenCV's videoio with its FFmpeg backend.
#include <opencv2/videoio.hpp>

#include "video_io.h"

namespace regard::tracking::internal {
namespace {

class FfmpegSource final : public VideoSource {
 public:
  bool Open(const std::string& path) { return capture_.open(path, cv::CAP_FFMPEG); }
  int width() const override { return static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH)); }
  int height() const override { return static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT)); }
  double frames_per_second() const override { return capture_.get(cv::CAP_PROP_FPS); }
  double frame_count() const override { return capture_.get(cv::CAP_PROP_FRAME_COUNT); }
  bool Read(cv::Mat* frame) override { return capture_.read(*frame); }
  double position_ms() const override { return capture_.get(cv::CAP_PROP_POS_MSEC); }

 private:
  cv::VideoCapture capture_;
};

class FfmpegSink final : public VideoSink {
 public:
  bool Open(const std::string& path, int fourcc, double fps, int width, int height, bool colour) {
    return writer_.open(path, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height), colour);
  }
  void Write(const cv::Mat& frame) override { writer_.write(frame); }
  void Close() override { writer_.release(); }

 private:
  cv::VideoWriter writer_;
};

class FfmpegIo final : public VideoIo {
 public:
  std::unique_ptr<VideoSource> OpenRead(const std::string& path) override {
    auto s = std::make_unique<FfmpegSource>();
    if (!s->Open(path)) return nullptr;
    return s;
  }
  std::unique_ptr<VideoSink> OpenWrite(const std::string& path, int fourcc, double fps, int width, int height,
                                       bool colour) override {
    auto s = std::make_unique<FfmpegSink>();
    if (!s->Open(path, fourcc, fps, width, height, colour)) return nullptr;
    return s;
  }
};

}  // namespace
}  // namespace regard::tracking::internal

extern "C" regard::tracking::internal::VideoIo* regard_video_io() {
  static regard::tracking::internal::FfmpegIo io;
  return &io;
}
