#include "regard/core/suggest.h"

#include <gtest/gtest.h>

namespace regard {
namespace {

TEST(DidYouMean, TheNearestWithinTwoEditsOrAWordCutShort) {
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(EditDistance("fille", "file"), 1u);
  const std::vector<std::string> commands = {"inspect", "events", "bake", "render", "run"};
  EXPECT_EQ(DidYouMean("inspec", commands), "; did you mean 'inspect'?");
  EXPECT_EQ(DidYouMean("bkae", commands), "; did you mean 'bake'?");  // two changes
  EXPECT_EQ(DidYouMean("rn", commands), "; did you mean 'run'?");
  EXPECT_EQ(DidYouMean("frobnicate", commands), "");
  EXPECT_EQ(DidYouMean("shadow", {"exact", "shadowmap", "none"}), "; did you mean 'shadowmap'?");
  EXPECT_EQ(DidYouMean("sh", {"shadowmap"}), "");  // too short to be a word cut short
}

}  // namespace
}  // namespace regard
