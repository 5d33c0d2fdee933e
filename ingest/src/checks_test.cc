#include "regard/ingest/checks.h"

#include <gtest/gtest.h>

#include "regard/ingest/ingest.h"

namespace regard::ingest {
namespace {

std::vector<Timestamp> At(std::initializer_list<double> ms) {
  std::vector<Timestamp> v;
  for (double t : ms) v.push_back(FromMilliseconds(t));
  return v;
}

TEST(MeasureTimestamps, RegularStreamHasItsRateAndNoAnomalies) {
  std::vector<Timestamp> s;
  for (int i = 0; i < 1000; ++i) s.push_back(i * 2'000'000);  // 500 Hz
  TimestampReport r = MeasureTimestamps(s, {}, {});
  EXPECT_EQ(r.samples, 1000);
  EXPECT_DOUBLE_EQ(r.measured_rate_hz, 500.0);
  EXPECT_EQ(r.median_step, 2'000'000);
  EXPECT_EQ(r.step_iqr_ms, 0.0);
  EXPECT_EQ(r.non_monotonic + r.duplicates + r.clock_jumps + r.gaps, 0);
}

TEST(MeasureTimestamps, CountsBackwardsDuplicatesGapsAndJumpsWithTheirIndices) {
  // 10 ms steps; index 3 duplicates, index 5 steps back, index 8 is a 30 ms gap, index 10 a 5 s jump.
  // 25 -> 40 is 15 ms, exactly gap_factor (1.5) × the median: not past it, so no gap.
  auto s = At({0, 10, 20, 20, 30, 25, 40, 50, 80, 90, 5090, 5100});
  TimestampReport r = MeasureTimestamps(s, {}, {});
  EXPECT_EQ(r.duplicates, 1);
  EXPECT_EQ(r.first_duplicates, std::vector<std::int64_t>{3});
  EXPECT_EQ(r.non_monotonic, 1);
  EXPECT_EQ(r.first_non_monotonic, std::vector<std::int64_t>{5});
  EXPECT_EQ(r.clock_jumps, 1);
  EXPECT_EQ(r.first_jumps, std::vector<std::int64_t>{10});
  EXPECT_EQ(r.gaps, 2);  // 50 -> 80 and the jump
  EXPECT_EQ(r.longest_step, FromMilliseconds(5000));
}

TEST(MeasureTimestamps, DeclaredPausesAreNeitherJumpsNorGaps) {
  auto s = At({0, 10, 20, 5020, 5030});
  TimestampReport r = MeasureTimestamps(s, {FromMilliseconds(5018)}, {});
  EXPECT_EQ(r.clock_jumps, 0);
  EXPECT_EQ(r.gaps, 0);
}

// A Pupil Cloud gaze.csv whose timestamps (ns) are given.
std::string CloudCsv(std::initializer_list<std::int64_t> ns) {
  std::string csv =
      "section id,recording id,timestamp [ns],gaze x [px],gaze y [px],worn,fixation id,blink id,azimuth "
      "[deg],elevation [deg]\n";
  int i = 0;
  for (auto t : ns) csv += "s,r," + std::to_string(t) + "," + std::to_string(100 + i++) + ",200,1,,,0,0\n";
  return csv;
}

TEST(TimestampPolicy, WarnKeepsFileOrderRepairSortsErrorFails) {
  const std::string csv = CloudCsv({1000, 3000, 2000, 4000});
  IngestOptions o;
  auto warned = ReadRecordingFromMemory(csv, "gaze.csv", o);
  ASSERT_TRUE(warned.ok()) << warned.status().ToString();
  EXPECT_EQ(warned->samples[1].time, 3000);
  ASSERT_EQ(warned->info.warnings.size(), 1u);
  EXPECT_NE(warned->info.warnings[0].find("1 timestamps step backwards"), std::string::npos);

  o.timestamps.non_monotonic = AnomalyPolicy::kRepair;
  auto repaired = ReadRecordingFromMemory(csv, "gaze.csv", o);
  ASSERT_TRUE(repaired.ok());
  EXPECT_EQ(repaired->samples[1].time, 2000);
  EXPECT_EQ(repaired->samples[1].eye(Eye::kCombined).plane.x, 102.0f);  // the row moved with its time

  o.timestamps.non_monotonic = AnomalyPolicy::kError;
  auto failed = ReadRecordingFromMemory(csv, "gaze.csv", o);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().message(), "gaze.csv: 1 timestamps step backwards (first at sample index 2)");
}

TEST(TimestampPolicy, DuplicatesRepairKeepsTheFirst) {
  IngestOptions o;
  o.timestamps.duplicates = AnomalyPolicy::kRepair;
  auto r = ReadRecordingFromMemory(CloudCsv({1000, 2000, 2000, 3000}), "gaze.csv", o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->samples.size(), 3u);
  EXPECT_EQ(r->samples[1].eye(Eye::kCombined).plane.x, 101.0f);
}

TEST(TimestampPolicy, ClockJumpCanBeAnError) {
  std::vector<std::int64_t> ns;
  IngestOptions o;
  o.timestamps.clock_jumps = AnomalyPolicy::kError;
  auto r =
      ReadRecordingFromMemory(CloudCsv({0, 4'000'000, 8'000'000, 12'000'000, 9'000'000'000}), "gaze.csv", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("1 clock jumps"), std::string::npos);
  o.timestamps.clock_jumps = AnomalyPolicy::kRepair;
  EXPECT_EQ(o.Check(), "timestamps.clock_jumps: kRepair is not offered (use kWarn or kError)");
}

}  // namespace
}  // namespace regard::ingest
