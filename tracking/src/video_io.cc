#include "video_io.h"

#include <filesystem>

#include "regard/core/module.h"

namespace regard::tracking::internal {

Result<VideoIo*> VideoIoModule() {
  REGARD_ASSIGN_OR_RETURN(void* entry, LoadModuleEntry({.file = "libregard_video_io.so",
                                                        .env = "REGARD_VIDEO_IO",
                                                        .build_path = REGARD_VIDEO_IO_PATH,
                                                        .entry = "regard_video_io",
                                                        .what = "videos"}));
  static VideoIo* const io = reinterpret_cast<VideoIo* (*)()>(entry)();
  return io;
}

namespace {

// A codec's four characters as one code, the first in the lowest byte (as FFmpeg and OpenCV read it).
constexpr int Fourcc(char a, char b, char c, char d) {
  return (a & 255) | (b & 255) << 8 | (c & 255) << 16 | (d & 255) << 24;
}

}  // namespace

Result<std::unique_ptr<VideoSink>> CreateVideo(const std::string& path, double fps, int width, int height,
                                               bool colour) {
  const std::string ext = std::filesystem::path(path).extension().string();
  int fourcc = 0;
  if (ext == ".mkv")
    fourcc = Fourcc('F', 'F', 'V', '1');
  else if (ext == ".mp4")
    fourcc = Fourcc('m', 'p', '4', 'v');
  else if (ext == ".avi")
    fourcc = Fourcc('M', 'J', 'P', 'G');
  else
    return InvalidArgument(path + ": expected a .mkv, .mp4 or .avi file name (it picks the codec)");
  if (!(fps > 0)) return InvalidArgument(path + ": frames per second must be > 0");
  REGARD_ASSIGN_OR_RETURN(VideoIo * io, VideoIoModule());
  std::unique_ptr<VideoSink> sink = io->OpenWrite(path, fourcc, fps, width, height, colour);
  if (!sink) return IoError(path + ": FFmpeg cannot write this video");
  return sink;
}

}  // namespace regard::tracking::internal
