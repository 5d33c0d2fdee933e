// Subgroup filters: which participants a subgroup holds, as an expression over their attributes,
//   group == "expert"      age < 30      condition != "control" and (age >= 30 or gender == "f")
// Comparisons: == != < <= > >=; a quoted value compares as text, a bare number as a number (an
// attribute that is not a number is then false, never an error at run time). Combine with and, or,
// not and parentheses; `true` holds everyone. Attribute names: letters, digits, '_', '.', '-'.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "regard/core/status.h"

namespace regard::studies {

// A participant attribute as written in the study file: its text, and its number when it is one.
struct Attribute {
  std::string text;
  std::optional<double> number;
};
using Attributes = std::map<std::string, Attribute>;

class Filter {
 public:
  // Errors give the 1-based column and what was expected there ("column 7: expected a value (a
  // quoted text or a number) after '=='").
  static Result<Filter> Parse(const std::string& expression);
  bool Matches(const Attributes& attributes) const;
  // The attribute names the expression uses (to check them against the participants).
  const std::set<std::string>& names() const { return names_; }
  const std::string& expression() const { return expression_; }

  struct Node;

 private:
  std::shared_ptr<const Node> root_;
  std::set<std::string> names_;
  std::string expression_;
};

}  // namespace regard::studies
