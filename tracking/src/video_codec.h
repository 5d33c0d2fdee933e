// The codec a video file's name asks for (internal to tracking/).
#pragma once

#include <filesystem>
#include <opencv2/videoio.hpp>
#include <string>

#include "regard/core/status.h"

namespace regard::tracking::internal {

// .mkv: lossless FFV1, .mp4: MPEG-4 part 2, .avi: Motion JPEG; any other extension is an error.
inline Result<int> FourccFor(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".mkv") return cv::VideoWriter::fourcc('F', 'F', 'V', '1');
  if (ext == ".mp4") return cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  if (ext == ".avi") return cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  return InvalidArgument(path + ": expected a .mkv, .mp4 or .avi file name (it picks the codec)");
}

}  // namespace regard::tracking::internal
