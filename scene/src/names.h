// Warnings that name the nodes they are about list a few of them: one helper for the scene layer.
#pragma once

#include <string>
#include <vector>

namespace regard::scene::internal {

// The first five of `names` joined with ", ", and ", ..." after them if there are more.
inline std::string FirstNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t k = 0; k < names.size() && k < 5; ++k) out += (k ? ", " : "") + names[k];
  if (names.size() > 5) out += ", ...";
  return out;
}

}  // namespace regard::scene::internal
