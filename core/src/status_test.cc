#include "regard/core/status.h"

#include <gtest/gtest.h>

namespace regard {
namespace {

Result<int> ParsePositive(int v) {
  if (v <= 0) return InvalidArgument("value: expected > 0, got " + std::to_string(v));
  return v;
}

Status Doubled(int v, int* out) {
  REGARD_ASSIGN_OR_RETURN(int x, ParsePositive(v));
  *out = 2 * x;
  return OkStatus();
}

TEST(Status, DefaultIsOkAndErrorsCarryCodeAndMessage) {
  EXPECT_TRUE(Status().ok());
  Status s = ParseError("a.csv:3: expected a number");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_EQ(s.ToString(), "parse error: a.csv:3: expected a number");
}

TEST(Result, PropagatesErrorsThroughAssignOrReturn) {
  int out = 0;
  EXPECT_TRUE(Doubled(21, &out).ok());
  EXPECT_EQ(out, 42);
  Status s = Doubled(-1, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "value: expected > 0, got -1");
  EXPECT_EQ(out, 42);  // untouched on error
}

TEST(ResultDeathTest, ValueOfErrorIsProgrammerMisuse) {
  Result<int> r = NotFound("x");
  EXPECT_DEATH((void)r.value(), "internal check failed");
}

}  // namespace
}  // namespace regard
