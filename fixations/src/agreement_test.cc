#include "regard/fixations/agreement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "regard/fixations/detect.h"
#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::fixations {
namespace {

using C = SampleClass;

TEST(CohensKappa, ClosedFormCases) {
  std::vector<C> a = {C::kFixation, C::kFixation, C::kSaccade, C::kSaccade};
  EXPECT_DOUBLE_EQ(CohensKappa(a, a, C::kFixation), 1.0);
  std::vector<C> flipped = {C::kSaccade, C::kSaccade, C::kFixation, C::kFixation};
  EXPECT_DOUBLE_EQ(CohensKappa(a, flipped, C::kFixation), -1.0);
  // 2x2 table both=40, only_ref=10, only_det=20, neither=30: po=0.7, pe=0.5*0.6+0.5*0.4=0.5 -> 0.4
  std::vector<C> r, d;
  auto add = [&](int n, C x, C y) {
    for (int i = 0; i < n; ++i) r.push_back(x), d.push_back(y);
  };
  add(40, C::kFixation, C::kFixation);
  add(10, C::kFixation, C::kSaccade);
  add(20, C::kSaccade, C::kFixation);
  add(30, C::kSaccade, C::kSaccade);
  EXPECT_NEAR(CohensKappa(r, d, C::kFixation), 0.4, 1e-12);
  EXPECT_TRUE(std::isnan(
      CohensKappa(std::vector<C>(5, C::kFixation), std::vector<C>(5, C::kFixation), C::kFixation)));
}

TEST(MatchEvents, EarliestOverlappingUnusedDetection) {
  // Reference A overlaps detections 1 and 2; B overlaps 2 only (taken by A) -> B unmatched.
  std::vector<Interval> ref = {{10, 30}, {28, 40}, {100, 120}};
  std::vector<Interval> det = {{12, 20}, {25, 35}, {200, 210}};
  EventMatch m = MatchEvents(ref, det);
  EXPECT_EQ(m.matched, 2);  // A-1, B-2
  EXPECT_DOUBLE_EQ(m.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.recall, 2.0 / 3.0);
  EXPECT_NEAR(m.onset_rms_samples, std::sqrt((4.0 + 9.0) / 2), 1e-12);
}

TEST(Andersson, CodersAgreeAsPublished) {
  REGARD_DATA_OR_SKIP(mn, "andersson2017/img/TL20_img_konijntjes_labelled_MN.tsv");
  REGARD_DATA_OR_SKIP(ra, "andersson2017/img/TL20_img_konijntjes_labelled_RA.tsv");
  ingest::IngestOptions o;
  o.mapping_file = testing::SourceDir() / "bench/data/andersson2017.format.yaml";
  auto a = ingest::ReadRecording(mn, o), b = ingest::ReadRecording(ra, o);
  ASSERT_TRUE(a.ok() && b.ok());
  auto ca = ClassesFromLabels(a->labels[0], AnderssonClasses());
  auto cb = ClassesFromLabels(b->labels[0], AnderssonClasses());
  const double k = CohensKappa(ca, cb, C::kFixation);
  EXPECT_GT(k, 0.4);
  EXPECT_LE(k, 1.0);
}

// The recommended presets keep their figures on the benchmark's development files (docs/accuracy.md:
// pictures 0.73, dots 0.80 / 0.70, mean over files and both coders, files whose coder marks the class),
// and stay above tobii-ivt and the textbook I-VT there.
TEST(Andersson, TheRecommendedPresetsKeepTheirAgreement) {
  REGARD_DATA_OR_SKIP(root, "andersson2017");
  ingest::IngestOptions o;
  o.mapping_file = testing::SourceDir() / "bench/data/andersson2017.format.yaml";
  auto mean_kappa = [&](const char* kind, const char* preset, C c) {
    double sum = 0;
    int n = 0;
    for (const auto& f : std::filesystem::directory_iterator(root / kind)) {
      auto rec = ingest::ReadRecording(f.path(), o);
      EXPECT_TRUE(rec.ok()) << f.path();
      if (!rec.ok()) continue;
      const auto ref = ClassesFromLabels(rec->labels[0], AnderssonClasses());
      if (std::find(ref.begin(), ref.end(), c) == ref.end()) continue;
      auto d = Detect(*rec, *MakeDetectorConfig("", preset, {}));
      EXPECT_TRUE(d.ok());
      const double k = CohensKappa(ref, d->labels, c);
      if (std::isfinite(k)) sum += k, ++n;
    }
    return n ? sum / n : kNaN;
  };
  const double pictures = mean_kappa("img", "adaptive-static", C::kFixation);
  EXPECT_GT(pictures, 0.70);                                                 // 0.73
  EXPECT_GT(pictures, mean_kappa("img", "tobii-ivt", C::kFixation) + 0.04);  // 0.66
  EXPECT_GT(mean_kappa("dots", "adaptive-moving", C::kFixation), 0.75);      // 0.80; tobii-ivt 0.09
  EXPECT_GT(mean_kappa("dots", "adaptive-moving", C::kPursuit), 0.65);       // 0.70
  EXPECT_GT(mean_kappa("img", "adaptive-static", C::kPso), 0.55);            // 0.64; coders 0.66
}

TEST(VendorEvents, EyeLinkFixationsBecomeSampleClasses) {
  REGARD_DATA_OR_SKIP(path, "eyelink/mono500.asc.gz");
  auto rec = ingest::ReadRecording(path);
  ASSERT_TRUE(rec.ok());
  auto c = ClassesFromVendorEvents(*rec, EventKind::kFixation, C::kFixation);
  EXPECT_EQ(RunsOf(c, C::kFixation).size(), 12u);
  // EFIX L 7196724 7197122 400: 200 samples at 500 Hz.
  EXPECT_EQ(RunsOf(c, C::kFixation)[0].last - RunsOf(c, C::kFixation)[0].first + 1, 200);
}

TEST(VendorEvents, PupilPlayerFixationsAreReproducedWithItsOwnMeasure) {
  // Pupil Player's export (tutorial10): its fixations.csv lists 36 fixations of its 3D I-DT, whose
  // dispersion column is the largest pairwise angle of the gaze_point_3d directions. The pupil-3d
  // preset (1.5°, 80-220 ms, maximum pairwise angle) on eye-in-head gaze, keeping the samples Pupil
  // keeps inside its blinks, matches 33 of them (F1 0.92; docs/accuracy.md).
  REGARD_DATA_OR_SKIP(path, "pupil-core-tutorials/tutorial10_export/gaze_positions.csv");
  auto rec = ingest::ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  auto config = MakeDetectorConfig("", "pupil-3d", {});
  ASSERT_TRUE(config.ok());
  ASSERT_EQ(config->idt.dispersion, Dispersion::kMaxAngle);
  config->angles.frame = GazeFrame::kHead;
  config->angles.vendor_blinks = false;
  auto d = Detect(*rec, *config);
  ASSERT_TRUE(d.ok());
  const std::vector<Interval> pupil = VendorIntervals(*rec, EventKind::kFixation);
  ASSERT_EQ(pupil.size(), 36u);
  const EventMatch m = MatchEvents(pupil, EventIntervals(d->events, EventKind::kFixation));
  EXPECT_GE(m.matched, 32) << m.detected << " detected";
  EXPECT_GT(m.f1, 0.88);
}

}  // namespace
}  // namespace regard::fixations
