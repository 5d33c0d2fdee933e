#include "regard/tracking/markers.h"

#include <opencv2/aruco.hpp>
#include <utility>

#include "aruco.h"

namespace regard::tracking {

namespace {

const std::vector<std::pair<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME>>& Families() {
  using namespace cv::aruco;
  static const std::vector<std::pair<std::string, PREDEFINED_DICTIONARY_NAME>> kFamilies = {
      {"aruco4x4_50", DICT_4X4_50},
      {"aruco4x4_100", DICT_4X4_100},
      {"aruco4x4_250", DICT_4X4_250},
      {"aruco4x4_1000", DICT_4X4_1000},
      {"aruco5x5_50", DICT_5X5_50},
      {"aruco5x5_100", DICT_5X5_100},
      {"aruco5x5_250", DICT_5X5_250},
      {"aruco5x5_1000", DICT_5X5_1000},
      {"aruco6x6_50", DICT_6X6_50},
      {"aruco6x6_100", DICT_6X6_100},
      {"aruco6x6_250", DICT_6X6_250},
      {"aruco6x6_1000", DICT_6X6_1000},
      {"aruco7x7_50", DICT_7X7_50},
      {"aruco7x7_100", DICT_7X7_100},
      {"aruco7x7_250", DICT_7X7_250},
      {"aruco7x7_1000", DICT_7X7_1000},
      {"aruco_original", DICT_ARUCO_ORIGINAL},
      {"apriltag16h5", DICT_APRILTAG_16h5},
      {"apriltag25h9", DICT_APRILTAG_25h9},
      {"apriltag36h10", DICT_APRILTAG_36h10},
      {"apriltag36h11", DICT_APRILTAG_36h11},
  };
  return kFamilies;
}

}  // namespace

namespace internal {
Result<cv::Ptr<cv::aruco::Dictionary>> DictionaryOf(const std::string& family) {
  for (const auto& [name, dict] : Families())
    if (name == family) return cv::aruco::getPredefinedDictionary(dict);
  return InvalidArgument("unknown marker family '" + family + "' (expected one of " + MarkerFamilyNames() +
                         ")");
}
}  // namespace internal
using internal::DictionaryOf;

bool IsMarkerFamily(const std::string& family) {
  for (const auto& f : Families())
    if (f.first == family) return true;
  return false;
}

std::string MarkerFamilyNames() {
  std::string out;
  for (const auto& f : Families()) out += (out.empty() ? "" : ", ") + f.first;
  return out;
}

std::string DetectOptions::Check() const {
  if (window_px < 1 || window_px > 20) return "window_px: must be in [1, 20]";
  return "";
}

Result<std::vector<MarkerSighting>> DetectMarkers(const GrayImage& image, const std::string& family,
                                                  const DetectOptions& options) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("detect markers: " + e);
  REGARD_ASSIGN_OR_RETURN(cv::Ptr<cv::aruco::Dictionary> dict, DictionaryOf(family));
  if (image.width <= 0 || image.height <= 0 || !image.pixels ||
      image.stride < static_cast<std::size_t>(image.width))
    return InvalidArgument("detect markers: an empty image (or a row stride shorter than its width)");
  const cv::Mat gray(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels),
                     image.stride);
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod =
      options.subpixel ? cv::aruco::CORNER_REFINE_SUBPIX : cv::aruco::CORNER_REFINE_NONE;
  params->cornerRefinementWinSize = options.window_px;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray, dict, corners, ids, params);
  std::vector<MarkerSighting> out(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    out[i].id = ids[i];
    for (std::size_t k = 0; k < 4; ++k) out[i].corners[k] = Vec2d(corners[i][k].x, corners[i][k].y);
  }
  return out;
}

Result<std::vector<std::uint8_t>> DrawMarker(const std::string& family, int id, int pixels) {
  REGARD_ASSIGN_OR_RETURN(cv::Ptr<cv::aruco::Dictionary> dict, DictionaryOf(family));
  if (id < 0 || id >= dict->bytesList.rows)
    return InvalidArgument("marker " + family + " " + std::to_string(id) + ": the family has ids 0 to " +
                           std::to_string(dict->bytesList.rows - 1));
  const int bits = dict->markerSize + 2;  // the code and its black border
  if (pixels < bits)
    return InvalidArgument("draw marker: " + std::to_string(pixels) + " pixels cannot show " +
                           std::to_string(bits) + " cells a side");
  cv::Mat img;
  cv::aruco::drawMarker(dict, id, pixels, img, 1);
  return std::vector<std::uint8_t>(img.datastart, img.dataend);
}

}  // namespace regard::tracking
