#include "regard/studies/filter.h"

#include <gtest/gtest.h>

namespace regard::studies {
namespace {

Attributes Person(const std::string& group, double age, const std::string& gender = "f") {
  return {{"group", {group, std::nullopt}},
          {"age", {std::to_string(static_cast<int>(age)), age}},
          {"gender", {gender, std::nullopt}}};
}

bool Match(const std::string& expr, const Attributes& a) {
  auto f = Filter::Parse(expr);
  EXPECT_TRUE(f.ok()) << expr << ": " << f.status().ToString();
  return f.ok() && f->Matches(a);
}

TEST(Filter, ComparesTextAndNumbers) {
  const Attributes expert29 = Person("expert", 29), novice41 = Person("novice", 41, "m");
  EXPECT_TRUE(Match("group == \"expert\"", expert29));
  EXPECT_FALSE(Match("group == \"expert\"", novice41));
  EXPECT_TRUE(Match("group != 'expert'", novice41));
  EXPECT_TRUE(Match("age < 30", expert29));
  EXPECT_FALSE(Match("age < 30", novice41));
  EXPECT_TRUE(Match("age >= 41", novice41));
  EXPECT_FALSE(Match("age > 41", novice41));
  EXPECT_TRUE(Match("age <= 29.5", expert29));
  EXPECT_TRUE(Match("true", novice41));
}

TEST(Filter, CombinesWithPrecedenceAndParentheses) {
  const Attributes a = Person("expert", 50, "m");
  // and binds tighter than or: (false and false) or true.
  EXPECT_TRUE(Match("group == \"novice\" and age < 30 or gender == \"m\"", a));
  EXPECT_FALSE(Match("group == \"novice\" and (age < 30 or gender == \"m\")", a));
  EXPECT_TRUE(Match("not (age < 30)", a));
  EXPECT_FALSE(Match("not not (age < 30)", a));
  auto f = Filter::Parse("group == \"x\" or (age < 3 and gender != \"f\")");
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->names(), (std::set<std::string>{"age", "gender", "group"}));
}

TEST(Filter, AMissingOrNonNumericAttributeIsFalseNotAnError) {
  const Attributes a = {{"age", {"unknown", std::nullopt}}};
  EXPECT_FALSE(Match("age < 30", a));
  EXPECT_FALSE(Match("age >= 30", a));
  EXPECT_TRUE(Match("age != 30", a));
  EXPECT_FALSE(Match("group == \"expert\"", a));
  EXPECT_TRUE(Match("group != \"expert\"", a));
}

TEST(Filter, ErrorsNameTheColumnAndWhatWasExpected) {
  auto bare = Filter::Parse("group == expert");
  ASSERT_FALSE(bare.ok());
  EXPECT_EQ(bare.status().message(),
            "column 10: expected a value (a quoted text or a number) after the comparison, got 'expert' "
            "(quote text: \"expert\")");
  auto op = Filter::Parse("age = 30");
  ASSERT_FALSE(op.ok());
  EXPECT_EQ(op.status().message(), "column 5: expected a comparison (== != < <= > >=) after 'age'");
  auto paren = Filter::Parse("(age < 30");
  ASSERT_FALSE(paren.ok());
  EXPECT_EQ(paren.status().message(), "column 10: expected ')'");
  auto tail = Filter::Parse("age < 30 age > 2");
  ASSERT_FALSE(tail.ok());
  EXPECT_EQ(tail.status().message(), "column 10: expected 'and', 'or' or the end, got 'age > 2'");
  auto open = Filter::Parse("group == \"exp");
  ASSERT_FALSE(open.ok());
  EXPECT_EQ(open.status().message(), "column 14: unterminated text: expected a closing \"");
  EXPECT_FALSE(Filter::Parse("").ok());
}

}  // namespace
}  // namespace regard::studies
