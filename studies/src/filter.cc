#include "regard/studies/filter.h"

#include <cctype>
#include <charconv>
#include <cmath>

namespace regard::studies {

struct Filter::Node {
  enum class Op { kTrue, kAnd, kOr, kNot, kEq, kNe, kLt, kLe, kGt, kGe } op = Op::kTrue;
  std::shared_ptr<const Node> a, b;  // operands of and/or/not
  std::string name;                  // a comparison's attribute
  Attribute value;                   // and what it is compared with
  bool quoted = false;               // text comparison (else numeric)
};

namespace {

using Node = Filter::Node;

bool ParseNumber(const std::string& s, double* out) {
  const char* b = s.data() + (!s.empty() && s[0] == '+');
  const auto r = std::from_chars(b, s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*out);
}

struct Parser {
  const std::string& s;
  std::size_t i = 0;
  std::set<std::string>* names;
  std::string error;

  void Skip() {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  }
  bool Fail(const std::string& what) {
    if (error.empty()) error = "column " + std::to_string(i + 1) + ": " + what;
    return false;
  }
  static bool NameChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  }
  // A keyword (and, or, not, true) as a whole word at the cursor.
  bool Word(const char* w) {
    Skip();
    const std::size_t n = std::char_traits<char>::length(w);
    if (s.compare(i, n, w) != 0 || (i + n < s.size() && NameChar(s[i + n]))) return false;
    i += n;
    return true;
  }
  std::shared_ptr<const Node> Or() {
    auto left = And();
    while (left && Word("or")) {
      auto right = And();
      if (!right) return nullptr;
      auto n = std::make_shared<Node>();
      n->op = Node::Op::kOr, n->a = left, n->b = right;
      left = n;
    }
    return left;
  }
  std::shared_ptr<const Node> And() {
    auto left = Unary();
    while (left && Word("and")) {
      auto right = Unary();
      if (!right) return nullptr;
      auto n = std::make_shared<Node>();
      n->op = Node::Op::kAnd, n->a = left, n->b = right;
      left = n;
    }
    return left;
  }
  std::shared_ptr<const Node> Unary() {
    if (Word("not")) {
      auto inner = Unary();
      if (!inner) return nullptr;
      auto n = std::make_shared<Node>();
      n->op = Node::Op::kNot, n->a = inner;
      return n;
    }
    if (Word("true")) return std::make_shared<Node>();
    Skip();
    if (i < s.size() && s[i] == '(') {
      ++i;
      auto inner = Or();
      if (!inner) return nullptr;
      Skip();
      if (i >= s.size() || s[i] != ')') return Fail("expected ')'"), nullptr;
      ++i;
      return inner;
    }
    return Comparison();
  }
  std::shared_ptr<const Node> Comparison() {
    Skip();
    const std::size_t start = i;
    while (i < s.size() && NameChar(s[i])) ++i;
    if (i == start)
      return Fail(i < s.size() ? std::string("expected an attribute name, got '") + s[i] + "'"
                               : "expected an attribute name"),
             nullptr;
    auto n = std::make_shared<Node>();
    n->name = s.substr(start, i - start);
    names->insert(n->name);
    Skip();
    static const std::pair<const char*, Node::Op> kOps[] = {{"==", Node::Op::kEq}, {"!=", Node::Op::kNe},
                                                            {"<=", Node::Op::kLe}, {">=", Node::Op::kGe},
                                                            {"<", Node::Op::kLt},  {">", Node::Op::kGt}};
    bool found = false;
    for (const auto& [text, op] : kOps)
      if (s.compare(i, std::char_traits<char>::length(text), text) == 0) {
        n->op = op, i += std::char_traits<char>::length(text), found = true;
        break;
      }
    if (!found) return Fail("expected a comparison (== != < <= > >=) after '" + n->name + "'"), nullptr;
    Skip();
    if (i < s.size() && (s[i] == '"' || s[i] == '\'')) {
      const char q = s[i++];
      const std::size_t from = i;
      while (i < s.size() && s[i] != q) ++i;
      if (i >= s.size()) return Fail(std::string("unterminated text: expected a closing ") + q), nullptr;
      n->value.text = s.substr(from, i - from);
      n->quoted = true;
      ++i;
      return n;
    }
    const std::size_t from = i;
    while (i < s.size() && (NameChar(s[i]) || s[i] == '+')) ++i;
    const std::string word = s.substr(from, i - from);
    double v = 0;
    if (word.empty() || !ParseNumber(word, &v))
      return i = from,
             Fail("expected a value (a quoted text or a number) after the comparison" +
                  (word.empty() ? std::string() : ", got '" + word + "' (quote text: \"" + word + "\")")),
             nullptr;
    n->value = {word, v};
    return n;
  }
};

bool Eval(const Node& n, const Attributes& at) {
  using Op = Node::Op;
  switch (n.op) {
    case Op::kTrue:
      return true;
    case Op::kAnd:
      return Eval(*n.a, at) && Eval(*n.b, at);
    case Op::kOr:
      return Eval(*n.a, at) || Eval(*n.b, at);
    case Op::kNot:
      return !Eval(*n.a, at);
    default:
      break;
  }
  const auto it = at.find(n.name);
  if (it == at.end()) return n.op == Op::kNe;  // a participant without the attribute differs from any value
  const Attribute& a = it->second;
  int cmp = 0;
  if (n.quoted) {
    cmp = a.text.compare(n.value.text);
  } else {
    if (!a.number) return n.op == Op::kNe;
    cmp = *a.number < *n.value.number ? -1 : *a.number > *n.value.number ? 1 : 0;
  }
  switch (n.op) {
    case Op::kEq:
      return cmp == 0;
    case Op::kNe:
      return cmp != 0;
    case Op::kLt:
      return cmp < 0;
    case Op::kLe:
      return cmp <= 0;
    case Op::kGt:
      return cmp > 0;
    case Op::kGe:
      return cmp >= 0;
    default:
      return false;
  }
}

}  // namespace

Result<Filter> Filter::Parse(const std::string& expression) {
  Filter f;
  f.expression_ = expression;
  Parser p{expression, 0, &f.names_, {}};
  f.root_ = p.Or();
  if (f.root_) {
    p.Skip();
    if (p.i < expression.size()) {
      p.Fail("expected 'and', 'or' or the end, got '" + expression.substr(p.i) + "'");
      f.root_ = nullptr;
    }
  }
  if (!f.root_) return InvalidArgument(p.error);
  return f;
}

bool Filter::Matches(const Attributes& attributes) const { return root_ && Eval(*root_, attributes); }

}  // namespace regard::studies
