#include "regard/tradeoffs/tradeoffs.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "regard/core/files.h"
#include "regard/testing/support.h"

namespace regard::tradeoffs {
namespace {

TEST(MarkPareto, KeepsThePointsNoOtherBeats) {
  TradeOff t;
  // (cost, error): b is beaten by a (cheaper and better), d ties c on error but costs more.
  for (auto [name, cost, error] :
       {std::tuple{"a", 1.0, 0.1}, {"b", 2.0, 0.2}, {"c", 3.0, 0.01}, {"d", 4.0, 0.01}, {"e", 0.5, 0.5}})
    t.points.push_back(Point{name, cost, cost, error, {}, false, false});
  MarkPareto(&t);
  std::string front;
  for (const Point& p : t.points)
    if (p.pareto) front += p.setting;
  EXPECT_EQ(front, "ace");
}

TEST(TradeOffs, UnknownNamesAreRefusedWithTheKnownOnes) {
  Options o;
  o.only = {"resolutoin"};
  auto r = RunTradeOffs(o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "no trade-off 'resolutoin' (expected one of: resolution, visibility, cutoff, baker, detectors, "
            "por, dwell, triangles, targets, savings, savings-large)");
}

// The quick run of two trade-offs, with properties that can fail: finer textures reproduce the
// reference better; a larger cut-off drops less, about as the flat-surface closed form says.
TEST(TradeOffs, QuickRunMeasuresWhatTheTheorySays) {
  Options o;
  o.quick = true;
  o.only = {"resolution", "cutoff"};
  auto r = RunTradeOffs(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 2u);
  const TradeOff& res = (*r)[0];
  ASSERT_EQ(res.points.size(), 5u);  // 32², 64², 128², 256², automatic
  for (std::size_t i = 1; i < 4; ++i)
    EXPECT_LT(res.points[i].error, res.points[i - 1].error) << res.points[i].setting;
  EXPECT_GT(res.points[0].error, 10 * res.points[3].error);  // 32² against 256²: far coarser
  EXPECT_TRUE(res.points[4].is_default);
  EXPECT_DOUBLE_EQ(res.points[4].relative_cost, 1.0);
  const TradeOff& cut = (*r)[1];
  ASSERT_EQ(cut.points.size(), 5u);  // k = 1.5, 2, 2.5, 3, 4
  for (std::size_t i = 0; i < cut.points.size(); ++i) {
    const Point& p = cut.points[i];
    if (i > 0) {
      EXPECT_LT(p.error, cut.points[i - 1].error) << p.setting;
    }
    // On an unbounded flat surface e^(−k²/2); a product's edges end the surface within a few σ,
    // taking more of the far tail than of the middle, so the cut itself drops less, never more
    // (within the reference's own 4e-6).
    EXPECT_LT(p.error, p.extra.at("planar_dropped") + 1e-5) << p.setting;
    EXPECT_GT(p.error, 0.0) << p.setting;
  }
  EXPECT_TRUE(cut.points[3].is_default);
  EXPECT_EQ(cut.points[3].setting, "k = 3");

  // The files: a CSV row per point, bench.json with the machine, charts where gnuplot runs.
  const auto dir = regard::testing::TempDir() / "bench";
  const Machine m = DescribeMachine();
  EXPECT_GT(m.cores, 0);
  EXPECT_FALSE(m.cpu.empty());
  int charts = 0;
  std::string why;
  ASSERT_TRUE(Write(*r, m, true, dir, &charts, &why).ok());
  auto csv = ReadWholeFile(dir / "cutoff.csv");
  ASSERT_TRUE(csv.ok());
  std::stringstream lines(*csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "setting,seconds_per_event,relative_cost,error,default,pareto,planar_dropped");
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 5);
  auto json = ReadWholeFile(dir / "bench.json");
  ASSERT_TRUE(json.ok());
  const nlohmann::json j = nlohmann::json::parse(*json);
  EXPECT_EQ(j["machine"]["cores"], m.cores);
  EXPECT_EQ(j["tradeoffs"][0]["points"].size(), 5u);
  if (why.empty()) {
    EXPECT_EQ(charts, 2);
    auto svg = ReadWholeFile(dir / "resolution.svg");
    ASSERT_TRUE(svg.ok());
    EXPECT_NE(svg->find("<svg"), std::string::npos);
    EXPECT_NE(svg->find("Pareto front"), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(dir / "cutoff.png"));
  } else {
    GTEST_LOG_(INFO) << "no charts: " << why;
  }
}

// The presets against the benchmark's coders (its 30 files, pictures and dots; ~1 s):
// the pursuit-aware I-VDT agrees with the coders on moving dots far better than plain I-VT, I-VT
// better than dwell mode everywhere, and each preset's time per sample is measured.
TEST(TradeOffs, DetectorsAgainstTheCodersOfTheBenchmark) {
  REGARD_DATA_OR_SKIP(data, "andersson2017/img");
  Options o;
  o.quick = true;
  o.only = {"detectors"};
  o.data_dir = data.parent_path().parent_path();
  auto r = RunTradeOffs(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const TradeOff& t = (*r)[0];
  std::map<std::string, const Point*> by;
  for (const Point& p : t.points) by[p.setting] = &p;
  ASSERT_TRUE(by.count("tobii-ivt") && by.count("ivdt-pursuit") && by.count("dwell"));
  EXPECT_GT(by["ivdt-pursuit"]->extra.at("fixation_kappa_dots"),
            by["tobii-ivt"]->extra.at("fixation_kappa_dots") + 0.2);
  EXPECT_GT(by["tobii-ivt"]->extra.at("fixation_kappa_pictures"),
            by["dwell"]->extra.at("fixation_kappa_pictures") + 0.3);
  EXPECT_GT(by["tobii-ivt"]->extra.at("fixation_kappa_pictures"), 0.5);
  EXPECT_TRUE(by["tobii-glasses"]->is_default);
  for (const Point& p : t.points) EXPECT_GT(p.seconds, 0.0) << p.setting;
  // Without the data, asked for by name: an error naming what is missing.
  o.data_dir = regard::testing::TempDir();
  auto missing = RunTradeOffs(o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no benchmark recordings"), std::string::npos);
}

// The point of regard's methods with planted truth: a fence of 2 cm bars every 10 cm, 0.3 m before
// the poster, takes a fifth of the cyclopean rays (0.3 m wrong each: ~0.06 m on average) at every
// distance; vergence's error grows about with the square of the distance; hybrid beats ray
// casting everywhere, since vergence picks the poster behind the bar.
TEST(TradeOffs, PointOfRegardMethodsAgainstPlantedTruth) {
  Options o;
  o.quick = true;
  o.only = {"por"};
  auto r = RunTradeOffs(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const TradeOff& t = (*r)[0];
  ASSERT_EQ(t.points.size(), 4u);
  const Point &ray = t.points[0], &projection = t.points[2], &hybrid = t.points[3];
  EXPECT_EQ(ray.setting, "raycast");
  EXPECT_TRUE(ray.is_default);
  for (const char* z : {"0.5", "1", "2", "4"}) {
    const std::string key = std::string("error_m_at_") + z + "m";
    EXPECT_GT(ray.extra.at(key), 0.04) << key;
    EXPECT_LT(ray.extra.at(key), 0.11) << key;
    EXPECT_LT(hybrid.extra.at(key), ray.extra.at(key)) << key;
  }
  EXPECT_GT(projection.extra.at("error_m_at_4m"), 8 * projection.extra.at("error_m_at_1m"));
  EXPECT_LT(hybrid.extra.at("error_m_at_0.5m"), 0.01);
}

// Dwell against fixation mode on a simulated study (quick: two shoppers × 10 s at 100 Hz): dwell
// bakes about every sample (100 a second less blinks and losses), fixation mode a few events a
// second; both follow the planted dwell per product, and their maps look alike.
TEST(TradeOffs, DwellModeBakesEverySampleAndLooksLikeFixationMode) {
  Options o;
  o.quick = true;
  o.only = {"dwell"};
  auto r = RunTradeOffs(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const TradeOff& t = (*r)[0];
  ASSERT_EQ(t.points.size(), 2u);
  const Point &fix = t.points[0], &dwell = t.points[1];
  EXPECT_TRUE(fix.is_default);
  EXPECT_GT(dwell.extra.at("events_per_s_of_recording"), 80.0);
  EXPECT_LT(dwell.extra.at("events_per_s_of_recording"), 100.0);
  EXPECT_GT(fix.extra.at("events_per_s_of_recording"), 1.0);
  EXPECT_LT(fix.extra.at("events_per_s_of_recording"), 5.0);
  EXPECT_NEAR(dwell.extra.at("mean_event_s"), 0.01, 1e-9);  // one sample period
  EXPECT_GT(fix.extra.at("mean_event_s"), 0.18);            // the planted fixations: 180–600 ms
  EXPECT_GT(dwell.relative_cost, 10.0);
  EXPECT_GT(fix.extra.at("objects_cc"), 0.8);
  EXPECT_GT(dwell.extra.at("objects_cc"), 0.8);
  EXPECT_GT(fix.extra.at("texels_cc_between_modes"), 0.9);
}

// The growth charts: shelves of more triangles and of more targets, each point with its scene's
// size, relative to the smallest; drawn as time against size (no front).
TEST(TradeOffs, CostAgainstTheScenesSize) {
  Options o;
  o.quick = true;
  o.only = {"triangles", "targets"};
  auto r = RunTradeOffs(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 2u);
  const TradeOff &tri = (*r)[0], &tar = (*r)[1];
  ASSERT_EQ(tri.points.size(), 2u);
  ASSERT_EQ(tar.points.size(), 2u);
  EXPECT_GT(tri.points[1].extra.at("triangles"), 3 * tri.points[0].extra.at("triangles"));
  EXPECT_EQ(tri.points[0].extra.at("targets"), 40.0);
  EXPECT_EQ(tar.points[0].extra.at("targets"), 10.0);
  EXPECT_EQ(tar.points[1].extra.at("targets"), 65.0);
  EXPECT_DOUBLE_EQ(tar.points[0].relative_cost, 1.0);
  for (const TradeOff* t : {&tri, &tar})
    for (const Point& p : t->points) {
      EXPECT_GT(p.seconds, 0.0) << p.setting;
      EXPECT_FALSE(p.pareto) << p.setting;  // no front on a growth chart
    }
  const auto dir = regard::testing::TempDir() / "growth";
  int charts = 0;
  std::string why;
  ASSERT_TRUE(Write(*r, DescribeMachine(), true, dir, &charts, &why).ok());
  if (why.empty()) {
    EXPECT_EQ(charts, 2);
    auto svg = ReadWholeFile(dir / "targets.svg");
    ASSERT_TRUE(svg.ok());
    EXPECT_NE(svg->find("targets (products on the shelf"), std::string::npos);
  }
}

TEST(TradeOffs, TheAutomaticChoicesSaveMemoryAndTimeAgainstOneFixedSize) {
  Options o;
  o.quick = true;
  o.only = {"savings"};
  auto r = RunTradeOffs(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 1u);
  const TradeOff& t = (*r)[0];
  ASSERT_EQ(t.points.size(), 3u);
  const Point &culled = t.points[0], &paper = t.points[1], &automatic = t.points[2];
  EXPECT_TRUE(automatic.is_default);
  // The paper's procedure and culling give the same textures up to how shadow maps settle a texel
  // (block by block when culled, texel by texel over the whole UV space); only the work differs.
  // Which is faster is the benchmark's to say (BM_BakeAgainstPaperBaseline: 1.9-2.0x), not a
  // wall-clock assert here: on a loaded machine this quick run's 0.3 ms can come out either way.
  EXPECT_EQ(culled.error, 0.0);
  EXPECT_LT(paper.error, 1e-3);
  for (const Point& p : t.points) EXPECT_GT(p.seconds, 0.0) << p.setting;
  // Storing every texel of 12 targets at 512² (the quick run's fixed size) in double: 12 × 2 MiB.
  EXPECT_NEAR(paper.extra.at("dense_texture_mb"), 12 * 512.0 * 512 * 8 / 1e6, 1e-6);
  // Blocks on first touch hold less than that, and the automatic sizes far less.
  EXPECT_LT(culled.extra.at("texture_mb"), culled.extra.at("dense_texture_mb"));
  EXPECT_LT(automatic.extra.at("texture_mb"), culled.extra.at("texture_mb"));
  EXPECT_LT(automatic.extra.at("dense_texture_mb"), 0.5 * culled.extra.at("dense_texture_mb"));
  EXPECT_LT(automatic.extra.at("surface_mb"), culled.extra.at("surface_mb"));
  EXPECT_GE(automatic.extra.at("unshared_surface_mb"), automatic.extra.at("surface_mb"));
  // Coarser than 1024², the automatic textures blur: an error above zero, and a small one.
  EXPECT_GT(automatic.error, 0.0);
  EXPECT_LT(automatic.error, 0.2);
}

}  // namespace
}  // namespace regard::tradeoffs
