// Round trips: simulated truth -> vendor file -> reader, compared value by value.
#include "regard/ingest/synthetic.h"

#include <gtest/gtest.h>

#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

Simulation Small() {
  SimulationOptions o;
  o.duration_s = 5;
  o.rate_hz = 100;
  o.seed = 3;
  return Simulate(o);
}

TEST(Simulate, PlantsFixationsBlinksAndTargetsAtTheirDistance) {
  Simulation sim = Small();
  ASSERT_EQ(sim.recording.samples.size(), 500u);
  EXPECT_GE(sim.fixations.size(), 8u);  // 5 s / (≤ 450 + ≤ 114) ms (main-sequence saccades of ≤ 42°)
  EXPECT_EQ(sim.blink_samples, 15);     // one 150 ms blink at 100 Hz (3.85..4.0 s)
  const GazeSample& s = sim.recording.samples[0];
  // Vergence of two rays with 0.05° noise at 1 m: depth error ~ Z²·δγ/IPD, a few centimetres.
  EXPECT_NEAR(glm::length(s.point_of_regard), 1.0f, 0.1f);
  EXPECT_FLOAT_EQ(s.eye(Eye::kLeft).origin.x, -0.0315f);
}

TEST(Simulate, SaccadesFollowTheMainSequence) {
  // A saccade's duration is 2.2 ms/° × amplitude + 21 ms: measure each planted gap between fixations
  // against the angle between them (at 1000 Hz, without blinks).
  SimulationOptions o;
  o.duration_s = 20;
  o.rate_hz = 1000;
  o.noise_deg = 0;
  o.blink_every_s = 0;
  Simulation sim = Simulate(o);
  ASSERT_GT(sim.fixations.size(), 30u);
  for (std::size_t k = 0; k + 1 < sim.fixations.size(); ++k) {
    const double amplitude =
        RadToDeg(AngleBetween(sim.fixations[k].direction, sim.fixations[k + 1].direction));
    const double gap_ms = ToMilliseconds(sim.fixations[k + 1].start - sim.fixations[k].end);
    // Azimuth/elevation steps are not exactly great-circle angles: allow 10 % and two samples.
    EXPECT_NEAR(gap_ms, 2.2 * amplitude + 21.0, 0.1 * (2.2 * amplitude + 21.0) + 2.0) << k;
  }
}

TEST(Simulate, TobiiG3RoundTripKeepsDirectionsAndLoss) {
  Simulation sim = Small();
  auto dir = testing::TempDir();
  ASSERT_TRUE(WriteTobiiG3(sim.recording, dir / "gazedata.gz").ok());
  auto rec = ReadRecording(dir / "gazedata.gz");
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->info.format, "tobii-g3");
  ASSERT_EQ(rec->samples.size(), sim.recording.samples.size());
  for (std::size_t i = 0; i < rec->samples.size(); ++i) {
    const GazeSample& a = sim.recording.samples[i];
    const GazeSample& b = rec->samples[i];
    EXPECT_NEAR(static_cast<double>(b.time), static_cast<double>(a.time), 500.0);  // written in µs
    for (Eye e : {Eye::kLeft, Eye::kRight}) {
      ASSERT_EQ(a.eye(e).valid(), b.eye(e).valid()) << i;
      if (!a.eye(e).valid()) continue;
      // Directions written with 9 decimals, then stored as float: ~1e-7 rad.
      EXPECT_LT(AngleBetween(a.eye(e).direction, b.eye(e).direction), 1e-6) << i;
      EXPECT_NEAR(a.eye(e).origin.x, b.eye(e).origin.x, 1e-7);
    }
  }
}

TEST(Simulate, PupilCoreRoundTripMapsEyesAndFrames) {
  Simulation sim = Small();
  auto dir = testing::TempDir();
  ASSERT_TRUE(WritePupilCoreCsv(sim.recording, dir / "gaze_positions.csv").ok());
  auto rec = ReadRecording(dir / "gaze_positions.csv");
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  ASSERT_EQ(rec->samples.size(), 500u);
  std::int64_t low = 0;
  for (std::size_t i = 0; i < 500; ++i) {
    const GazeSample& a = sim.recording.samples[i];
    const GazeSample& b = rec->samples[i];
    if (!a.eye(Eye::kLeft).valid()) {
      low += b.eye(Eye::kCombined).status == SampleStatus::kLowConfidence;
      continue;
    }
    EXPECT_LT(AngleBetween(a.eye(Eye::kLeft).direction, b.eye(Eye::kLeft).direction), 1e-6);
    EXPECT_LT(AngleBetween(a.eye(Eye::kRight).direction, b.eye(Eye::kRight).direction), 1e-6);
    EXPECT_NEAR(b.eye(Eye::kRight).origin.x, 0.0315f, 1e-6f);
  }
  EXPECT_EQ(low, sim.blink_samples);
}

TEST(Simulate, OptionsCheckNamesTheField) {
  SimulationOptions o;
  o.rate_hz = 0;
  EXPECT_EQ(o.Check(), "rate_hz: must be in (0, 10000]");
  o = {};
  o.blink_ms = 5000;
  EXPECT_EQ(o.Check(), "blink_ms: must be shorter than blink_every_s");
}

}  // namespace
}  // namespace regard::ingest
