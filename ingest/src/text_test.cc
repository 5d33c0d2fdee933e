#include "text.h"

#include <gtest/gtest.h>

namespace regard::ingest::detail {
namespace {

TEST(SplitFields, PlainQuotedAndEmptyFields) {
  std::vector<std::string_view> f;
  SplitFields("a,,\"b,c\",d", ',', &f);
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0], "a");
  EXPECT_EQ(f[1], "");
  EXPECT_EQ(f[2], "b,c");
  EXPECT_EQ(f[3], "d");
  SplitFields("x;y;", ';', &f);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[2], "");
}

TEST(SplitWhitespace, RunsOfSpacesAndTabs) {
  std::vector<std::string_view> f;
  SplitWhitespace("7196720\t  512.8\t  394.5\t 1063.0\t...", &f);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f[1], "512.8");
  EXPECT_EQ(f[4], "...");
}

TEST(ParseDouble, AcceptsNumbersWithBlanksAndPlusRejectsTheRest) {
  double v = 0;
  EXPECT_TRUE(ParseDouble(" +1.5e3 ", &v));
  EXPECT_EQ(v, 1500.0);
  EXPECT_TRUE(ParseDouble("-0.1313713051", &v));
  EXPECT_DOUBLE_EQ(v, -0.1313713051);
  EXPECT_FALSE(ParseDouble("", &v));
  EXPECT_FALSE(ParseDouble("1.2.3", &v));
  EXPECT_FALSE(ParseDouble("abc", &v));
  EXPECT_FALSE(ParseDouble("12abc", &v));
  std::int64_t i = 0;
  EXPECT_TRUE(ParseInt64("638342794000115346", &i));
  EXPECT_EQ(i, 638342794000115346);
  EXPECT_FALSE(ParseInt64("1.5", &i));
}

TEST(Row, NamesTheColumnAndTheBadValue) {
  std::vector<std::string_view> header{"t", "x"};
  Columns c(header);
  std::vector<std::string_view> fields{"1", "oops"};
  Row r(fields, c);
  EXPECT_EQ(r.Number(0), 1.0);
  EXPECT_TRUE(std::isnan(r.Number(1)));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error(), "column 'x': expected a number, got 'oops'");
  std::vector<std::string_view> empty{"", "2"};
  Row r2(empty, c);
  EXPECT_TRUE(std::isnan(r2.Number(0)));
  EXPECT_TRUE(r2.ok());
  r2.Required(0);
  EXPECT_EQ(r2.error(), "column 't': expected a number, got an empty field");
}

}  // namespace
}  // namespace regard::ingest::detail
