#include "regard/core/suggest.h"

#include <algorithm>

namespace regard {

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string DidYouMean(const std::string& word, const std::vector<std::string>& choices) {
  std::string best;
  std::size_t best_d = 3;  // at most two edits away
  for (const std::string& c : choices)
    if (const std::size_t d = EditDistance(word, c); d < best_d) best_d = d, best = c;
  for (const std::string& c : choices)
    if (best.empty() && word.size() >= 3 && c.rfind(word, 0) == 0) best = c;
  return best.empty() ? "" : "; did you mean '" + best + "'?";
}

}  // namespace regard
