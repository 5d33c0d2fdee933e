#include "regard/ingest/quality.h"

#include <gtest/gtest.h>

#include "regard/ingest/synthetic.h"

namespace regard::ingest {
namespace {

TEST(MeasureQuality, RecoversPlantedPrecisionAndLoss) {
  SimulationOptions o;
  o.duration_s = 60;
  o.rate_hz = 250;
  o.noise_deg = 0.1;
  o.seed = 7;
  Simulation sim = Simulate(o);
  QualityReport q = MeasureQuality(sim.recording);
  EXPECT_EQ(q.samples, 15000);
  EXPECT_NEAR(q.timestamps.measured_rate_hz, 250.0, 1e-9);
  const double planted_loss = static_cast<double>(sim.blink_samples) / 15000.0;
  EXPECT_GT(sim.blink_samples, 0);
  for (Eye e : {Eye::kLeft, Eye::kRight}) {
    const EyeQuality& eq = q.eyes[static_cast<int>(e)];
    EXPECT_NEAR(eq.loss_share, planted_loss, 1e-15);  // 1 - valid/n against blinks/n
    EXPECT_EQ(eq.by_status[static_cast<int>(SampleStatus::kBlink)], sim.blink_samples);
    // STD = σ√2 and RMS-S2S = 2σ for white noise of σ per axis. Each stable window holds 50
    // samples, so a window's estimate scatters by ~1/√(2·50) ≈ 10%; the median over ~100 windows
    // is within a few percent.
    ASSERT_GT(eq.precision_windows, 50);
    EXPECT_NEAR(eq.precision_std_deg, 0.1 * std::sqrt(2.0), 0.1 * std::sqrt(2.0) * 0.06);
    EXPECT_NEAR(eq.precision_rms_s2s_deg, 0.2, 0.2 * 0.06);
  }
  EXPECT_NEAR(q.binocular_loss_share, planted_loss, 1e-15);
}

TEST(MeasureQuality, ScreenPixelsWithoutGeometryHaveNoPrecision) {
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kPlane);
  for (int i = 0; i < 100; ++i) {
    GazeSample s;
    s.time = i * 2'000'000;
    s.eye(Eye::kLeft).plane = Vec2f(500, 400);
    s.eye(Eye::kLeft).status = SampleStatus::kValid;
    rec.samples.Append(s);
  }
  QualityReport q = MeasureQuality(rec);
  EXPECT_EQ(q.eyes[0].loss_share, 0.0);
  EXPECT_TRUE(std::isnan(q.eyes[0].precision_std_deg));
  EXPECT_TRUE(std::isnan(q.binocular_loss_share));
}

}  // namespace
}  // namespace regard::ingest
