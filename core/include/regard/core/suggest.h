// "Did you mean": the closest of a list of names to a word a person typed (a study-file key, a
// subcommand, a flag), for error messages.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace regard {

// The Levenshtein distance between two words (single-character insertions, deletions, changes).
std::size_t EditDistance(const std::string& a, const std::string& b);

// "; did you mean 'x'?" for the choice at most two edits from `word` (the nearest; the first of
// equals), or one that `word` (3 characters or more) begins, as a word cut short ("shadow" for
// "shadowmap"); "" where none is that close.
std::string DidYouMean(const std::string& word, const std::vector<std::string>& choices);

}  // namespace regard
