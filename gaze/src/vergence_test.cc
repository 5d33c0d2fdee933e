#include "regard/gaze/vergence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

namespace regard::gaze {
namespace {

constexpr double kIpd = 0.063;
const Vec3d kLeft(-kIpd / 2, 0, 0), kRight(kIpd / 2, 0, 0);

// Rotates a unit direction by independent Gaussian angles (σ per axis) about two axes
// perpendicular to it.
Vec3d Noisy(const Vec3d& d, double sigma_deg, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, DegToRad(sigma_deg));
  const Vec3d e1 = glm::normalize(glm::cross(d, Vec3d(0, 1, 0))), e2 = glm::cross(e1, d);
  return glm::normalize(d + std::tan(n(*rng)) * e1 + std::tan(n(*rng)) * e2);
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(Vergence, ExactRaysMeetAtTheTarget) {
  for (VergenceMethod m : {VergenceMethod::kMidpoint, VergenceMethod::kProjection}) {
    VergenceOptions o;
    o.method = m;
    const Vec3d target(0.3, -0.2, -1.5);
    VergenceEstimate e =
        Vergence(kLeft, glm::normalize(target - kLeft), kRight, glm::normalize(target - kRight), o);
    ASSERT_TRUE(e.ok()) << ToString(e.status);
    EXPECT_NEAR(glm::distance(e.point, target), 0, 1e-9);
    EXPECT_NEAR(e.depth_m, glm::length(target), 1e-9);
    EXPECT_NEAR(e.baseline_m, kIpd, 1e-12);
    // σZ = Z² · √2 · 0.5° / IPD.
    EXPECT_NEAR(e.depth_sigma_m, e.depth_m * e.depth_m * std::sqrt(2.0) * DegToRad(0.5) / kIpd, 1e-12);
  }
}

TEST(Vergence, ParallelDivergentBehindAndTooFarAreFlagged) {
  const Vec3d ahead(0, 0, -1);
  EXPECT_EQ(Vergence(kLeft, ahead, kRight, ahead).status, DepthStatus::kParallel);
  // Each eye turned 1° outward: the rays meet behind the head.
  const Vec3d out_l = glm::normalize(Vec3d(-std::tan(DegToRad(1)), 0, -1));
  const Vec3d out_r = glm::normalize(Vec3d(std::tan(DegToRad(1)), 0, -1));
  EXPECT_EQ(Vergence(kLeft, out_l, kRight, out_r).status, DepthStatus::kDivergent);
  // The left eye looks straight ahead, the right eye left and a little backward: the lines cross
  // 6 mm behind the left eye, ahead of neither.
  const Vec3d left_back = glm::normalize(Vec3d(-1, 0, 0.1));
  EXPECT_EQ(Vergence(kLeft, ahead, kRight, left_back, {}).status, DepthStatus::kBehind);
  // 12 m away with the 10 m default limit.
  const Vec3d t(0, 0, -12);
  VergenceEstimate far = Vergence(kLeft, glm::normalize(t - kLeft), kRight, glm::normalize(t - kRight));
  EXPECT_EQ(far.status, DepthStatus::kTooFar);
  EXPECT_TRUE(std::isnan(far.depth_m));
  EXPECT_EQ(Vergence(kLeft, Vec3d(kNaN), kRight, ahead).status, DepthStatus::kInvalid);
  EXPECT_EQ(Vergence(kLeft, ahead, kLeft, ahead).status, DepthStatus::kInvalid);  // no baseline
}

struct DepthStats {
  double median_abs_error_m, median_error_m, flagged_share;
};

DepthStats Simulate(double z, double sigma_deg, VergenceMethod method, int n = 40000) {
  std::mt19937 rng(11);
  VergenceOptions o;
  o.method = method;
  o.max_depth_m = 1e9;  // count every estimate the geometry allows
  const Vec3d target(0, 0, -z);
  std::vector<double> abs_err, err;
  int flagged = 0;
  for (int i = 0; i < n; ++i) {
    VergenceEstimate e = Vergence(kLeft, Noisy(glm::normalize(target - kLeft), sigma_deg, &rng), kRight,
                                  Noisy(glm::normalize(target - kRight), sigma_deg, &rng), o);
    if (!e.ok()) {
      ++flagged;
      continue;
    }
    EXPECT_GT(e.depth_m, 0);
    err.push_back(e.depth_m - z);
    abs_err.push_back(std::abs(e.depth_m - z));
  }
  return {Median(abs_err), Median(err), static_cast<double>(flagged) / n};
}

TEST(Vergence, DepthErrorGrowsWithTheSquareOfDistance) {
  // 0.5° per axis and eye, IPD 63 mm: the vergence angle's noise is √2 · 0.5°, so the median
  // |δZ| is 0.674 · Z² · √2 · 0.5° / IPD = 3.3 cm at 0.5 m, 13 cm at 1 m, and (with the
  // asymmetry of 1/γ) 51 cm at 2 m.
  const double want[] = {0.033, 0.13, 0.51};
  const double z[] = {0.5, 1.0, 2.0};
  for (int k = 0; k < 3; ++k) {
    const DepthStats p = Simulate(z[k], 0.5, VergenceMethod::kProjection);
    const DepthStats m = Simulate(z[k], 0.5, VergenceMethod::kMidpoint);
    EXPECT_NEAR(m.median_abs_error_m, want[k], 0.1 * want[k]) << "midpoint, " << z[k] << " m";
    EXPECT_NEAR(p.median_abs_error_m, want[k], 0.1 * want[k]) << z[k] << " m";
    if (z[k] <= 1.0) {
      EXPECT_LT(std::abs(p.median_error_m), 0.01) << "projection bias at " << z[k] << " m";
    }
    std::printf(
        "Z %.1f m: projection median |dZ| %.4f m, bias %+.4f m; midpoint median |dZ| %.4f m, bias %+.4f m\n",
        z[k], p.median_abs_error_m, p.median_error_m, m.median_abs_error_m, m.median_error_m);
  }
}

TEST(Vergence, AtTwoMetresWithOneDegreeAboutATenthDivergeAndAllAreFlagged) {
  // γ = IPD / 2 m = 1.80°, its noise √2 · 1° = 1.41°: P(γ < 0) = Φ(-1.27) = 10 %.
  std::mt19937 rng(5);
  const Vec3d target(0, 0, -2);
  int diverging = 0, flagged_diverging = 0, flagged = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const Vec3d l = Noisy(glm::normalize(target - kLeft), 1.0, &rng);
    const Vec3d r = Noisy(glm::normalize(target - kRight), 1.0, &rng);
    // Diverging: the right eye's ray points further left than the left eye's, in the horizontal plane.
    const bool diverges = std::atan2(l.x, -l.z) < std::atan2(r.x, -r.z);
    VergenceEstimate e = Vergence(kLeft, l, kRight, r);
    diverging += diverges;
    flagged += !e.ok();
    flagged_diverging += diverges && !e.ok();
    if (e.ok()) {
      EXPECT_GT(e.depth_m, 0);
      EXPECT_LE(e.depth_m, 10.0);
    }
  }
  EXPECT_NEAR(diverging / static_cast<double>(n), 0.10, 0.01);
  EXPECT_EQ(flagged_diverging, diverging);
  EXPECT_GE(flagged, diverging);
}

}  // namespace
}  // namespace regard::gaze
