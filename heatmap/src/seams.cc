#include "regard/heatmap/seams.h"

#include <opencv2/imgproc.hpp>

#include "regard/core/status.h"

namespace regard::heatmap {

void DilateIntoGutters(std::vector<float>* values, int res, const std::vector<std::uint8_t>& covered,
                       int margin) {
  const std::size_t n = static_cast<std::size_t>(res) * res;
  REGARD_CHECK(values->size() == n && covered.size() == n);
  if (margin <= 0 || res <= 0) return;
  // distanceTransform measures from each non-zero pixel to the nearest zero one: zero = covered.
  cv::Mat gutter(res, res, CV_8U);
  bool any_covered = false;
  for (std::size_t i = 0; i < n; ++i) {
    gutter.data[i] = covered[i] ? 0 : 255;
    any_covered = any_covered || covered[i];
  }
  if (!any_covered) return;
  cv::Mat dist, labels;
  cv::distanceTransform(gutter, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // Each covered texel has its own label; the label's value is that texel's.
  std::vector<float> of_label(n + 1, 0.0f);
  const auto* lab = labels.ptr<std::int32_t>();
  for (std::size_t i = 0; i < n; ++i)
    if (covered[i]) of_label[static_cast<std::size_t>(lab[i])] = (*values)[i];
  const auto* d = dist.ptr<float>();
  for (std::size_t i = 0; i < n; ++i)
    if (!covered[i] && d[i] <= static_cast<float>(margin))
      (*values)[i] = of_label[static_cast<std::size_t>(lab[i])];
}

}  // namespace regard::heatmap
