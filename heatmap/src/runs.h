// How a bake on several threads splits its events into runs (internal to heatmap/).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace regard::heatmap::internal {

// Where each run of `count` events on `jobs` threads begins, and last `count` itself. Seven runs a
// thread of an eighth of its share each, then the rest (an eighth of each thread's share) in runs
// that halve after every `jobs` of them, down to 8 events (or the first runs' size): the threads
// take runs as they come free and finish within a small run of each other, even when one core runs
// slower than the other. The bounds depend on `count` and `jobs` alone, so that the sum, added run
// by run in order, does not depend on which thread baked which run.
inline std::vector<std::size_t> RunBounds(std::size_t count, std::size_t jobs) {
  jobs = std::max<std::size_t>(1, jobs);
  std::vector<std::size_t> bounds = {0};
  const std::size_t base = std::max<std::size_t>(1, count / (8 * jobs));
  for (std::size_t k = 0; k < 7 * jobs && bounds.back() + base <= count; ++k)
    bounds.push_back(bounds.back() + base);
  const std::size_t least = std::min<std::size_t>(8, base);
  for (std::size_t size = base / 2, k = 0; bounds.back() < count; ++k) {
    if (k == jobs) size /= 2, k = 0;
    bounds.push_back(std::min(count, bounds.back() + std::max(least, size)));
  }
  return bounds;
}

}  // namespace regard::heatmap::internal
