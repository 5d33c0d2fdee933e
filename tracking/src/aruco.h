// OpenCV's aruco dictionaries by regard's family names (internal to tracking/).
#pragma once

#include <opencv2/aruco.hpp>
#include <string>

#include "regard/core/status.h"

namespace regard::tracking::internal {

// The dictionary of `family` (markers.h's names); an unknown family is an error listing them.
Result<cv::Ptr<cv::aruco::Dictionary>> DictionaryOf(const std::string& family);

}  // namespace regard::tracking::internal
