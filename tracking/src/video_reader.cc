// SceneVideoReader: the video module (OpenCV's videoio, its FFmpeg backend), one frame at a time.
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "regard/core/files.h"
#include "regard/tracking/scene_video.h"
#include "video_io.h"

namespace regard::tracking {

struct SceneVideoReader::State {
  SceneVideo video;
  std::unique_ptr<internal::VideoSource> capture;
  cv::Mat decoded, gray;
  std::size_t next = 0;
  int width = 0, height = 0;
  double fps = 0;
  std::size_t container_frames = 0;
};

SceneVideoReader::SceneVideoReader(std::unique_ptr<State> state) : state_(std::move(state)) {}
SceneVideoReader::SceneVideoReader(SceneVideoReader&&) noexcept = default;
SceneVideoReader& SceneVideoReader::operator=(SceneVideoReader&&) noexcept = default;
SceneVideoReader::~SceneVideoReader() = default;

Result<SceneVideoReader> SceneVideoReader::Open(const SceneVideo& video) {
  REGARD_RETURN_IF_ERROR(CheckRegularFile(video.video));
  REGARD_ASSIGN_OR_RETURN(internal::VideoIo * io, internal::VideoIoModule());
  auto s = std::make_unique<State>();
  s->video = video;
  s->capture = io->OpenRead(video.video.string());
  if (!s->capture) return ParseError(video.video.string() + ": not a video that FFmpeg can decode");
  s->width = s->capture->width();
  s->height = s->capture->height();
  s->fps = s->capture->frames_per_second();
  const double n = s->capture->frame_count();
  s->container_frames = std::isfinite(n) && n > 0 ? static_cast<std::size_t>(n) : 0;
  if (s->width <= 0 || s->height <= 0)
    return ParseError(video.video.string() + ": the video has no picture size");
  return SceneVideoReader(std::move(s));
}

Result<bool> SceneVideoReader::Next(VideoFrame* frame) {
  State& s = *state_;
  if (!s.capture->Read(&s.decoded) || s.decoded.empty()) return false;
  const std::size_t index = s.next++;
  Timestamp time = 0;
  if (!s.video.frame_times.empty()) {
    if (index >= s.video.frame_times.size())
      return ParseError(s.video.video.string() + ": the video has more frames than the " +
                        std::to_string(s.video.frame_times.size()) + " times of " + s.video.times_file);
    time = s.video.frame_times[index];
  } else {
    time = s.video.clock.ClockOf(FromMilliseconds(s.capture->position_ms()));
  }
  if (s.decoded.cols != s.width || s.decoded.rows != s.height)
    return ParseError(s.video.video.string() + ": frame " + std::to_string(index) + " is " +
                      std::to_string(s.decoded.cols) + " x " + std::to_string(s.decoded.rows) +
                      ", the video " + std::to_string(s.width) + " x " + std::to_string(s.height));
  if (s.decoded.type() == CV_8UC3) {
    cv::cvtColor(s.decoded, s.gray, cv::COLOR_BGR2GRAY);
  } else if (s.decoded.type() == CV_8UC1) {
    s.gray = s.decoded;
  } else {
    return ParseError(s.video.video.string() + ": frame " + std::to_string(index) +
                      " decodes to a pixel type other than 8-bit colour or grey");
  }
  frame->index = index;
  frame->time = time;
  frame->image = GrayImage{s.gray.cols, s.gray.rows, s.gray.step[0], s.gray.data};
  return true;
}

int SceneVideoReader::width() const { return state_->width; }
int SceneVideoReader::height() const { return state_->height; }
double SceneVideoReader::frames_per_second() const { return state_->fps; }
std::size_t SceneVideoReader::frame_count() const {
  return state_->video.frame_times.empty() ? state_->container_frames : state_->video.frame_times.size();
}

}  // namespace regard::tracking
