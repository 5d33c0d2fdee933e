// UV seams: a target's texture holds its surface in charts (islands of UV space) with gutters of
// unused texels between them. A viewer's bilinear filter at a chart's edge mixes in gutter texels;
// left black, they draw dark seams along every UV cut. Dilation fills the gutter next to each chart
// with the chart's own edge values.
#pragma once

#include <cstdint>
#include <vector>

namespace regard::heatmap {

// Fills every gutter texel (covered[i] == 0) within `margin` texels of a chart with the value of the
// nearest covered texel (Euclidean distance; OpenCV's distance transform with a label per texel),
// so that a gutter between two charts is split between them at half way. Covered texels never
// change: no chart's values reach into another chart. `values` and `covered` are resolution²,
// row-major. margin ≤ 0 leaves the values as they are.
void DilateIntoGutters(std::vector<float>* values, int resolution, const std::vector<std::uint8_t>& covered,
                       int margin);

}  // namespace regard::heatmap
