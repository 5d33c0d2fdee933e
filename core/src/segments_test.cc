#include "regard/core/segments.h"

#include <gtest/gtest.h>

namespace regard {
namespace {

constexpr Timestamp kS = kNanosecondsPerSecond;

std::vector<Marker> Messages(const std::vector<std::pair<double, std::string>>& m) {
  std::vector<Marker> out;
  for (const auto& [t, text] : m) out.push_back({static_cast<Timestamp>(t * kS), "message", text});
  return out;
}

TEST(Segments, TrialsFromStartAndEndMessagesWithTheirConditions) {
  // EyeLink's convention: TRIALID, variables inside the trial, TRIAL_RESULT; markers out of order.
  const auto markers = Messages({{1, "TRIALID 7"},
                                 {1.5, "!V TRIAL_VAR condition easy"},
                                 {4, "TRIAL_RESULT 0"},
                                 {5, "TRIALID 8"},
                                 {9, "TRIAL_RESULT 1"},
                                 {6, "!V TRIAL_VAR condition hard"},
                                 {9.5, "!V TRIAL_VAR condition ignored"}});
  MarkerTrials o{"^TRIALID (\\S+)", "^TRIAL_RESULT", "TRIAL_VAR condition (\\w+)", "message"};
  auto s = SegmentsFromMarkers(markers, o, 20 * kS);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->size(), 2u);
  EXPECT_EQ((*s)[0].trial, "7");
  EXPECT_EQ((*s)[0].condition, "easy");
  EXPECT_EQ((*s)[0].start, 1 * kS);
  EXPECT_EQ((*s)[0].end, 4 * kS);
  EXPECT_EQ((*s)[1].trial, "8");
  EXPECT_EQ((*s)[1].condition, "hard");
  EXPECT_EQ((*s)[1].end, 9 * kS);
  EXPECT_EQ(CheckSegments(*s), "");
  // Another kind of marker is not looked at.
  o.kind = "sync_in";
  EXPECT_TRUE(SegmentsFromMarkers(markers, o, 20 * kS)->empty());
}

TEST(Segments, StartsWithoutEndsAndRepeatedNames) {
  const auto markers = Messages({{2, "block A"}, {5, "block B"}, {8, "block A"}});
  std::vector<std::string> warnings;
  auto s = SegmentsFromMarkers(markers, {"^block (\\w)", "", "", ""}, 10 * kS, &warnings);
  ASSERT_TRUE(s.ok());
  ASSERT_EQ(s->size(), 3u);
  EXPECT_EQ((*s)[0].end, 5 * kS);  // where the next starts
  EXPECT_EQ((*s)[2].trial, "A#2");
  EXPECT_EQ((*s)[2].end, 10 * kS);  // the recording's end
  EXPECT_TRUE(warnings.empty());  // no end pattern: nothing missing
  // With an end pattern that never comes, each trial is closed by the next, and that is said.
  s = SegmentsFromMarkers(markers, {"^block (\\w)", "^done", "", ""}, 10 * kS, &warnings);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->size(), 3u);
  EXPECT_EQ(warnings.size(), 3u);
  // Without a group, trials are numbered.
  s = SegmentsFromMarkers(markers, {"^block", "", "", ""}, 10 * kS);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ((*s)[1].trial, "2");
}

TEST(Segments, ABadPatternIsNamed) {
  auto s = SegmentsFromMarkers({}, {"TRIALID (", "", "", ""}, 0);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("the trials' start pattern 'TRIALID (' is not a regular expression"),
            std::string::npos)
      << s.status().message();
  EXPECT_FALSE(SegmentsFromMarkers({}, {"", "", "", ""}, 0).ok());
}

TEST(Segments, TrialsFromALabelColumnAreItsRuns) {
  SampleLabels l{"trial", {"", "shelf", "checkout"}, {0, 1, 1, 1, 0, 2, 2, 1}};
  std::vector<Timestamp> t;
  for (int i = 0; i < 8; ++i) t.push_back(i * kS / 10);
  const std::vector<Segment> s = SegmentsFromLabels(l, t, 8 * kS / 10);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].trial, "shelf");
  EXPECT_EQ(s[0].start, kS / 10);
  EXPECT_EQ(s[0].end, 4 * kS / 10);
  EXPECT_EQ(s[1].trial, "checkout");
  EXPECT_EQ(s[2].trial, "shelf#2");
  EXPECT_EQ(s[2].end, 8 * kS / 10);
  EXPECT_EQ(CheckSegments(s), "");
}

TEST(Segments, FixedWindowsAndLookups) {
  const std::vector<Segment> w = FixedWindows(10 * kS, 35 * kS, 10 * kS);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[2].trial, "3");
  EXPECT_EQ(w[2].end, 35 * kS);
  EXPECT_EQ(SegmentAt(w, 10 * kS), 0);
  EXPECT_EQ(SegmentAt(w, 20 * kS - 1), 0);
  EXPECT_EQ(SegmentAt(w, 20 * kS), 1);
  EXPECT_EQ(SegmentAt(w, 35 * kS), -1);
  EXPECT_EQ(SegmentAt(w, 9 * kS), -1);
  std::vector<Segment> gap = {{"a", "", 0, kS}, {"b", "", 2 * kS, 3 * kS}};
  EXPECT_EQ(SegmentAt(gap, kS + 1), -1);
  EXPECT_EQ(SegmentAt(gap, 2 * kS), 1);
  EXPECT_TRUE(FixedWindows(0, kS, 0).empty());
}

TEST(Segments, CheckNamesWhatIsWrong) {
  EXPECT_EQ(CheckSegments({{"a", "", 0, 2 * kS}, {"b", "", kS, 3 * kS}}),
            "trials 'a' and 'b' overlap at 1.000 s (trials are in time order and do not overlap)");
  EXPECT_EQ(CheckSegments({{"a", "", 0, kS}, {"a", "", kS, 2 * kS}}), "trial 'a' is named twice");
  EXPECT_EQ(CheckSegments({{"a", "", 11 * kS, 12 * kS}, {"b", "", 14 * kS, 13 * kS}}, 10 * kS),
            "trial 'b' ends (3.000 s) before it starts (4.000 s)");
}

}  // namespace
}  // namespace regard
