#include "regard/studies/run.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "cache.h"
#include "regard/core/events_tsv.h"
#include "regard/core/files.h"
#include "regard/core/geometry.h"
#include "regard/heatmap/export.h"
#include "regard/heatmap/render.h"
#include "regard/scene/registration.h"
#include "regard/scene/synth.h"
#include "regard/studies/simulate.h"
#include "regard/studies/viewer.h"
#include "regard/testing/support.h"
#include "regard/tracking/synth.h"

namespace regard::studies {
namespace {

namespace fs = std::filesystem;

// A small shelf and a simulated study on it: `per_group` experts (prefer cans) and novices (prefer
// cereal boxes), `seconds` each.
struct Fixture {
  fs::path dir;
  SimulatedStudy sim;
};

Fixture MakeStudy(const StudySimulationOptions& o) {
  Fixture f;
  f.dir = regard::testing::TempDir();
  scene::SupermarketOptions so;
  so.bays = 1;
  so.products = 20;
  so.label_resolution = 32;
  EXPECT_TRUE(scene::WriteSupermarket(so, (f.dir / "shelf.glb").string()).ok());
  auto sim = SimulateStudy((f.dir / "shelf.glb").string(), (f.dir / "study").string(), o);
  EXPECT_TRUE(sim.ok()) << sim.status().ToString();
  if (sim.ok()) f.sim = *sim;
  return f;
}

Fixture MakeStudy(int per_group, double seconds, std::uint32_t seed = 3,
                  const std::string& novices_prefer = "cereal") {
  StudySimulationOptions o;
  o.seed = seed;
  o.duration_s = seconds;
  for (SimulatedGroup& g : o.groups) g.participants = per_group;
  o.groups[1].preferred_kind = novices_prefer;
  return MakeStudy(o);
}

// The share of `kind` in the dwell of `per_object` (object name -> seconds).
double ShareOf(const std::map<std::string, double>& per_object, const std::string& kind) {
  double all = 0, k = 0;
  for (const auto& [name, s] : per_object) {
    all += s;
    if (name.size() > kind.size() && name.compare(name.size() - kind.size(), kind.size(), kind) == 0) k += s;
  }
  return all > 0 ? k / all : 0;
}

// tables/objects.csv as participant -> object -> dwell_s.
std::map<std::string, std::map<std::string, double>> DwellTable(const fs::path& out) {
  std::map<std::string, std::map<std::string, double>> t;
  std::ifstream in(out / "tables" / "objects.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "participant,trial,condition,object,measure,value");
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string p, trial, condition, o, m, v;
    std::getline(ss, p, ','), std::getline(ss, trial, ','), std::getline(ss, condition, ',');
    std::getline(ss, o, ','), std::getline(ss, m, ','), std::getline(ss, v, ',');
    if (m == "dwell_s") t[p][o] = std::stod(v);
  }
  return t;
}

TEST(RunStudy, RecoversThePlantedGroupDifferenceAndWritesEveryOutput) {
  const Fixture f = MakeStudy(3, 20);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  ASSERT_EQ(study->participants.size(), 6u);
  RunOptions o;
  o.out = (f.dir / "results").string();
  auto r = RunStudy(*study, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->failed, 0u) << r->BriefReport();
  const fs::path out = o.out;
  for (const char* p :
       {"index.html", "run.json", "tables/participants.csv", "tables/objects.csv",
        "tables/subgroup_objects.csv", "tables/similarity.csv", "subgroups/experts/scene_attention.glb",
        "subgroups/novices/scene_attention.glb", "comparisons/experts-vs-novices/report.html",
        "participants/expert-01/report.html", "participants/novice-03/participant.json"})
    EXPECT_TRUE(fs::exists(out / p)) << p;
  // Which detector made the events, with every option's value: in quality.json and the report.
  {
    std::ifstream in(out / "participants" / "expert-01" / "quality.json");
    const nlohmann::json q = nlohmann::json::parse(in);
    EXPECT_EQ(q["detector"]["method"], "ivt");
    EXPECT_EQ(q["detector"]["preset"], "tobii-glasses");
    EXPECT_EQ(q["detector"]["options"]["threshold_deg_s"], "100");
    std::ifstream page(out / "participants" / "expert-01" / "report.html");
    const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
    EXPECT_NE(html.find("ivt, preset tobii-glasses ("), std::string::npos);
    EXPECT_NE(html.find("threshold_deg_s 100"), std::string::npos);
  }
  // Each participant's measured dwell shares follow the planted ones (the detector splits and
  // merges some fixations, and a few land on a neighbour: within 0.12).
  const auto dwell = DwellTable(out);
  // Every participant has a row for every target (20 products) and for every other object anyone
  // looked at, zeros where it did not look.
  std::set<std::string> union_of_objects;
  std::size_t zeros = 0;
  for (const auto& [who, objects] : dwell)
    for (const auto& [object, s] : objects) union_of_objects.insert(object), zeros += s == 0;
  EXPECT_GE(union_of_objects.size(), 20u);
  for (const auto& [who, objects] : dwell) EXPECT_EQ(objects.size(), union_of_objects.size()) << who;
  EXPECT_GT(zeros, 0u);
  double experts_cans = 0, novices_cans = 0, experts_cereal = 0, novices_cereal = 0;
  for (const SimulatedParticipant& p : f.sim.participants) {
    ASSERT_TRUE(dwell.count(p.id)) << p.id;
    for (const char* kind : {"can", "cereal"})
      EXPECT_NEAR(ShareOf(dwell.at(p.id), kind), ShareOf(p.dwell_s, kind), 0.12) << p.id << " " << kind;
    (p.group == "expert" ? experts_cans : novices_cans) += ShareOf(dwell.at(p.id), "can") / 3;
    (p.group == "expert" ? experts_cereal : novices_cereal) += ShareOf(dwell.at(p.id), "cereal") / 3;
  }
  // The planted difference: experts look at cans, novices at cereal, each about half their time.
  EXPECT_GT(experts_cans, novices_cans + 0.2);
  EXPECT_GT(novices_cereal, experts_cereal + 0.2);
  // Each recording's calibration segment finds the planted tracker error (1° yaw, opposite ways for
  // the eyes, 0.5° pitch): the fitted correction's angle-axis within 0.1°, and the held-out targets'
  // accuracy at the noise's mean angle (0.25° per axis: 0.25 · √(π/2) = 0.31°).
  for (const SimulatedParticipant& p : f.sim.participants) {
    auto cal = ReadWholeFile(out / "participants" / p.id / "calibration.json");
    ASSERT_TRUE(cal.ok()) << p.id;
    const nlohmann::json c = nlohmann::json::parse(*cal);
    for (const char* eye : {"left", "right"}) {
      const double sign = std::string(eye) == "left" ? 1.0 : -1.0;
      EXPECT_NEAR(c[eye]["rotation_deg"][0].get<double>(), 0.5, 0.1) << p.id << " " << eye;
      EXPECT_NEAR(c[eye]["rotation_deg"][1].get<double>(), sign * 1.0, 0.1) << p.id << " " << eye;
      EXPECT_NEAR(c[eye]["rotation_deg"][2].get<double>(), 0.0, 0.1) << p.id << " " << eye;
    }
    auto events = ReadWholeFile(out / "participants" / p.id / "events.json");
    ASSERT_TRUE(events.ok());
    const double held_out = nlohmann::json::parse(*events)["calibration"]["held_out_mean_deg"].get<double>();
    EXPECT_NEAR(held_out, 0.31, 0.08) << p.id;
  }
  // A subgroup's EXR is its members' sum: check one target texel by texel.
  const std::string target = "product_0_0_0_cereal";
  auto sum = heatmap::ReadAttentionExr((out / "subgroups" / "all" / (target + ".exr")).string());
  ASSERT_TRUE(sum.ok()) << sum.status().ToString();
  std::vector<double> want(sum->values.size(), 0.0);
  int attended = 0;
  for (const Participant& p : study->participants) {
    auto e =
        heatmap::ReadAttentionExr((out / "participants" / p.id / "attention" / (target + ".exr")).string());
    if (!e.ok()) continue;
    ++attended;
    for (std::size_t k = 0; k < want.size(); ++k) want[k] += e->values[k];
  }
  ASSERT_GT(attended, 0);
  double peak = 0;
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_NEAR(sum->values[k], want[k], 1e-6 * std::max(1.0, want[k])) << k;
    peak = std::max(peak, want[k]);
  }
  EXPECT_GT(peak, 0);
  EXPECT_EQ(sum->metadata.at("members"), "6");
  EXPECT_EQ(sum->metadata.at("study_hash"), r->study_hash);
#if REGARD_WITH_GL
  // Reviewer renders: the same views of both subgroups (most of the picture, shelf and floor, is
  // the same; the heat maps are not), of their difference, and of each participant.
  auto experts = heatmap::ReadRenderPng((out / "subgroups/experts/renders/scene.png").string());
  auto novices = heatmap::ReadRenderPng((out / "subgroups/novices/renders/scene.png").string());
  ASSERT_TRUE(experts.ok() && novices.ok()) << experts.status().ToString();
  EXPECT_EQ(experts->width, 960);
  EXPECT_EQ(experts->height, 600);
  auto d = heatmap::CompareImages(*experts, *novices, 24);
  ASSERT_TRUE(d.ok());
  EXPECT_GT(d->share_over, 0.005);
  EXPECT_LT(d->share_over, 0.3);
  EXPECT_TRUE(fs::exists(out / "comparisons/experts-vs-novices/renders/scene.diff.png"));
  EXPECT_TRUE(fs::exists(out / "participants/expert-01/renders/scene.png"));
  // Each page's close-ups are of its own map's most attended targets: the experts' mostly cans, the
  // novices' mostly cereal (the planted preferences); a comparison's, of where the two differ most,
  // with both sides and the difference from the same cameras.
  auto close_ups = [&](const fs::path& dir, const std::string& kind) {
    int n = 0, of_kind = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (!e.is_regular_file() || name.rfind("product_", 0) != 0) continue;
      ++n, of_kind += name.find("_" + kind + ".") != std::string::npos;
    }
    EXPECT_EQ(n, 3) << dir;
    return of_kind;
  };
  const fs::path experts_dir = out / "subgroups/experts/renders",
                 novices_dir = out / "subgroups/novices/renders";
  EXPECT_GE(close_ups(novices_dir, "cereal"), 2);  // 3 of 3 when this was written
  EXPECT_LT(close_ups(experts_dir, "cereal"), close_ups(novices_dir, "cereal"));
  EXPECT_GT(close_ups(experts_dir, "can"), close_ups(novices_dir, "can"));
  const fs::path cmp = out / "comparisons/experts-vs-novices/renders";
  std::vector<std::string> diff_views, expert_views;
  for (const auto& e : fs::directory_iterator(cmp))
    if (e.is_regular_file()) diff_views.push_back(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(cmp / "experts"))
    expert_views.push_back(e.path().filename().string());
  ASSERT_EQ(diff_views.size(), 4u);
  EXPECT_EQ(expert_views.size(), 4u);
  for (const std::string& v : expert_views) {
    EXPECT_TRUE(fs::exists(cmp / "novices" / v)) << v;
    EXPECT_TRUE(fs::exists(cmp / (v.substr(0, v.size() - 4) + ".diff.png"))) << v;
  }
  auto comparison_page = ReadWholeFile(out / "comparisons/experts-vs-novices/report.html");
  ASSERT_TRUE(comparison_page.ok());
  EXPECT_NE(comparison_page->find(": sum |experts - novices| "), std::string::npos);
#endif
  // Every page opens with the way back to the index and its own data files, each of which exists;
  // its title names the study.
  for (auto [page, title, at_least] : {std::tuple{"participants/expert-01/report.html",
                                                  "study: " + study->name + " · participant expert-01", 7},
                                       std::tuple{"comparisons/experts-vs-novices/report.html",
                                                  "study: " + study->name + " · experts vs novices", 4}}) {
    auto html = ReadWholeFile(out / page);
    ASSERT_TRUE(html.ok()) << page;
    EXPECT_NE(html->find("<title>" + title + "</title>"), std::string::npos) << page;
    const std::size_t nav = html->find("<nav>"), end = html->find("</nav>");
    ASSERT_NE(nav, std::string::npos) << page;
    ASSERT_NE(end, std::string::npos) << page;
    const std::string links = html->substr(nav, end - nav);
    EXPECT_EQ(links.rfind("<nav><a href=\"../../index.html\">", 0), 0u) << links;
    int found = 0;
    for (std::size_t at = links.find("href=\""); at != std::string::npos;
         at = links.find("href=\"", at + 1)) {
      const std::size_t from = at + 6, to = links.find('"', from);
      EXPECT_TRUE(fs::exists((out / page).parent_path() / links.substr(from, to - from)))
          << page << ": " << links;
      ++found;
    }
    EXPECT_GE(found, at_least) << links;
  }
  auto index = ReadWholeFile(out / "index.html");
  ASSERT_TRUE(index.ok());
#if REGARD_WITH_GL
  EXPECT_NE(index->find("<figcaption>scene</figcaption>"), std::string::npos);
#endif
  // The web viewer's views: three subgroups, one difference, six participants, each with its scene
  // and its objects' figures (the browser test, Browser.TheViewerShowsTheStudy, looks at the pages).
  auto run = ReadWholeFile(out / "run.json");
  ASSERT_TRUE(run.ok());
  const nlohmann::json views = nlohmann::json::parse(*run)["viewer"]["views"];
  // The synthetic shelf's products each have their own UV space and no degenerate triangle.
  EXPECT_EQ(nlohmann::json::parse(*run)["scene_warnings"], nlohmann::json::array());
  ASSERT_EQ(views.size(), 10u);
  EXPECT_EQ(views[0]["key"], "subgroup:all");
  EXPECT_EQ(views[3]["key"], "difference:experts-vs-novices");
  EXPECT_EQ(views[3]["signed"], true);
  EXPECT_EQ(views[4]["kind"], "participant");
  for (const auto& v : views) {
    EXPECT_TRUE(fs::exists(out / v["glb"].get<std::string>())) << v["key"];
    if (v["kind"] == "difference")  // a click shows both subgroups' figures
      EXPECT_EQ(v["stats_from"], nlohmann::json::array({"subgroup:experts", "subgroup:novices"}));
    else
      EXPECT_FALSE(v["stats"].empty()) << v["key"];
  }
  // similarity.csv: each target's p, its Benjamini–Hochberg q (never below p) and Holm's p (never
  // below q); the objects and scene rows keep their plain p only.
  {
    std::ifstream in(out / "tables" / "similarity.csv");
    std::map<std::string, std::map<std::string, std::string>> by_object;
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> field;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) field.push_back(x);
      ASSERT_EQ(field.size(), 6u) << line;
      by_object[field[3]][field[4]] = field[5];
    }
    std::size_t tested = 0;
    for (const auto& [object, m] : by_object) {
      ASSERT_EQ(m.size(), 8u) << object;  // cc sim kl_ab kl_ba js p_js q_js p_js_holm
      if (object == "objects" || object == "scene") {
        EXPECT_EQ(m.at("q_js"), "NA") << object;
        continue;
      }
      if (m.at("p_js") == "NA") continue;
      ++tested;
      const double p = std::stod(m.at("p_js")), q = std::stod(m.at("q_js")), h = std::stod(m.at("p_js_holm"));
      EXPECT_GE(q, p - 1e-12) << object;
      EXPECT_GE(h, q - 1e-12) << object;
      EXPECT_LE(h, 1.0) << object;
    }
    EXPECT_GT(tested, 5u);
  }
  // An expert's figures for a can they looked at: the dwell in objects.csv.
  const nlohmann::json& e1 = views[4];
  const std::string who = e1["key"].get<std::string>().substr(std::string("participant:").size());
  for (const auto& [object, rows] : e1["stats"].items())
    EXPECT_NEAR(rows[0][1].get<double>(), dwell.at(who).at(object), 1e-9) << object;
  if (FindViewerScript().ok()) {
    EXPECT_TRUE(fs::exists(out / "viewer.html"));
    EXPECT_TRUE(fs::exists(out / "subgroups/experts/viewer.html"));
    EXPECT_TRUE(fs::exists(out / "viewer/data/9.js"));
    EXPECT_NE(index->find("href=\"viewer.html\""), std::string::npos);
  }
}

// similarity.csv's value of `measure` for `object`.
double Similarity(const fs::path& out, const std::string& object, const std::string& measure) {
  std::ifstream in(out / "tables" / "similarity.csv");
  std::string line;
  while (std::getline(in, line))
    if (line.find("," + object + "," + measure + ",") != std::string::npos)
      return std::stod(line.substr(line.rfind(',') + 1));
  ADD_FAILURE() << "no " << object << " " << measure;
  return kNaN;
}

// Five viewers a group: the permutation test over the whole shelf finds the planted preference,
// and finds nothing where both groups were simulated alike.
TEST(RunStudy, ThePermutationTestFindsThePlantedDifferenceAndNoneWhereThereIsNone) {
  for (const std::string& novices : {std::string("cereal"), std::string("can")}) {
    SCOPED_TRACE("novices prefer " + novices);
    const Fixture f = MakeStudy(5, 25, 11, novices);
    auto study = LoadStudy(f.sim.study_file);
    ASSERT_TRUE(study.ok()) << study.status().ToString();
    RunOptions o;
    o.out = (f.dir / "results").string();
    auto r = RunStudy(*study, o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->failed, 0u) << r->BriefReport();
    const double p = Similarity(o.out, "objects", "p_js"), js = Similarity(o.out, "objects", "js");
    std::printf("novices prefer %s: JS over the objects %.3f, p %.3f; over the texels %.3f, p %.3f\n",
                novices.c_str(), js, p, Similarity(o.out, "scene", "js"), Similarity(o.out, "scene", "p_js"));
    if (novices == "cereal") {
      EXPECT_LE(p, 0.02) << "JS " << js;
    } else {
      EXPECT_GT(p, 0.1) << "JS " << js;
    }
  }
}

TEST(RunStudy, ASecondRunDoesNothingAndAChangedSettingRerunsOnlyWhatDependsOnIt) {
  const Fixture f = MakeStudy(2, 10);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  RunOptions o;
  o.out = (f.dir / "results").string();
  std::map<std::string, int> cached, ran;
  o.progress = [&](const std::string& stage, const std::string&, std::size_t, std::size_t, bool c) {
    ++(c ? cached : ran)[stage];
  };
  ASSERT_TRUE(RunStudy(*study, o).ok());
  EXPECT_EQ(ran["events"], 4);
  EXPECT_EQ(ran["bake"], 4);
  cached.clear(), ran.clear();
  auto again = RunStudy(*study, o);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->summary_cached);
  EXPECT_EQ(cached["events"], 4);
  EXPECT_EQ(cached["gaze"], 4);
  EXPECT_EQ(cached["bake"], 4);
  EXPECT_EQ(cached["report"], 4);
  EXPECT_EQ(ran.size(), 0u);
  // A wider attention spread: only the bakes (and the summary) run again.
  cached.clear(), ran.clear();
  study->pipeline.bake.model.theta_deg = 1.5;
  auto wider = RunStudy(*study, o);
  ASSERT_TRUE(wider.ok());
  EXPECT_FALSE(wider->summary_cached);
  EXPECT_EQ(cached["events"], 4);
  EXPECT_EQ(cached["gaze"], 4);
  EXPECT_EQ(ran["bake"], 4);
  EXPECT_EQ(ran["report"], 4);
  // An interrupted bake (its key gone, a half-written folder left): only that participant's bake
  // runs again, and its textures are whole afterwards.
  const fs::path p1 = fs::path(o.out) / "participants" / "expert-01";
  fs::remove(p1 / "bake.key");
  fs::create_directories(p1 / "attention.partial");
  regard::testing::WriteFile(p1 / "attention.partial" / "half.exr", "not an image");
  cached.clear(), ran.clear();
  ASSERT_TRUE(RunStudy(*study, o).ok());
  EXPECT_EQ(ran["bake"], 1);
  EXPECT_EQ(cached["bake"], 3);
  EXPECT_FALSE(fs::exists(p1 / "attention.partial"));
  EXPECT_FALSE(fs::exists(p1 / "attention" / "half.exr"));

  // Outputs lost or changed behind the run's back (a second process, a hand edit): a stage is
  // unchanged only if every output it recorded is there with its hash.
  const fs::path p2 = fs::path(o.out) / "participants" / "novice-02";
  std::vector<fs::path> textures;
  for (const fs::path& t : fs::directory_iterator(p2 / "attention"))
    if (t.extension() == ".exr") textures.push_back(t);
  ASSERT_GE(textures.size(), 2u);
  fs::remove(textures[0]);
  std::ofstream(textures[1], std::ios::app) << "x";
  std::ofstream(p1 / "por.tsv", std::ios::app) << "x";
  fs::remove(fs::path(o.out) / "tables" / "similarity.csv");
  cached.clear(), ran.clear();
  ASSERT_TRUE(RunStudy(*study, o).ok());
  EXPECT_EQ(ran["gaze"], 1);  // expert-01's damaged por.tsv, written again the same
  EXPECT_EQ(ran["bake"], 1);  // novice-02's damaged textures (expert-01's bake inputs did not change)
  EXPECT_EQ(cached["bake"], 3);
  // Only novice-02's report: its bake made its attention folder afresh (the report's emissive
  // layers in it too); expert-01's gaze wrote the same por.tsv, so its bake and report held.
  EXPECT_EQ(ran["report"], 1);
  EXPECT_EQ(cached["report"], 3);
  EXPECT_TRUE(fs::exists(textures[0]));
  EXPECT_TRUE(fs::exists(fs::path(o.out) / "tables" / "similarity.csv"));
  cached.clear(), ran.clear();
  ASSERT_TRUE(RunStudy(*study, o).ok());
  EXPECT_EQ(cached["bake"], 4);
  EXPECT_EQ(ran.size(), 0u);
}

// `glb` as a .gltf whose buffer is the external file `bin_uri` (relative to the .gltf's folder).
void SplitGlb(const fs::path& glb, const fs::path& gltf, const std::string& bin_uri) {
  auto bytes = ReadWholeFile(glb);
  ASSERT_TRUE(bytes.ok());
  const std::string& b = *bytes;
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  const std::uint32_t json_length = u32(12);
  nlohmann::json doc = nlohmann::json::parse(b.substr(20, json_length));
  const std::size_t bin_length = doc["buffers"][0]["byteLength"];  // the chunk is padded to 4 bytes
  doc["buffers"][0]["uri"] = bin_uri;
  regard::testing::WriteFile(gltf, doc.dump());
  regard::testing::WriteFile(gltf.parent_path() / bin_uri, b.substr(28 + json_length, bin_length));
}

TEST(RunStudy, ASceneWithItsBufferInAnotherFolderNeedsThatFolderAndItsBytesAreInTheKeys) {
  const Fixture f = MakeStudy(1, 5);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  study->renders = false;
  fs::create_directories(f.dir / "scene"), fs::create_directories(f.dir / "assets");
  SplitGlb(f.dir / "shelf.glb", f.dir / "scene" / "shelf.gltf", "../assets/shelf.bin");
  study->scene = (f.dir / "scene" / "shelf.gltf").string();
  RunOptions o;
  o.out = (f.dir / "results").string();
  std::map<std::string, int> cached, ran;
  o.progress = [&](const std::string& stage, const std::string&, std::size_t, std::size_t, bool c) {
    ++(c ? cached : ran)[stage];
  };
  auto refused = RunStudy(*study, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("buffers[0].uri: "), std::string::npos)
      << refused.status().message();
  EXPECT_NE(refused.status().message().find("lies outside the folder"), std::string::npos);
  study->scene_resources = {(f.dir / "assets").string()};
  auto first = RunStudy(*study, o);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(ran["gaze"], 2);
  // One byte of the external buffer changed: the scene changed, so every point of regard is
  // located again (the recordings' events are not).
  {
    std::fstream bin(f.dir / "assets" / "shelf.bin", std::ios::in | std::ios::out | std::ios::binary);
    bin.seekg(-1, std::ios::end);
    const char last = static_cast<char>(bin.get());
    bin.seekp(-1, std::ios::end);
    bin.put(static_cast<char>(last ^ 1));
  }
  cached.clear(), ran.clear();
  auto second = RunStudy(*study, o);
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_EQ(cached["events"], 2);
  EXPECT_EQ(ran["gaze"], 2);
}

TEST(RunStudy, ASecondRunOnTheSameFolderIsRefusedWhileTheFirstHoldsIt) {
  // (Two participants of five seconds made LeakSanitizer's tracer crash at this test's exit every
  // time in the sanitizer build, after the test passed; four of ten seconds do not.)
  const Fixture f = MakeStudy(2, 10);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  study->renders = false;  // not what this test is about
  RunOptions o;
  o.out = (f.dir / "results").string();
  fs::create_directories(o.out);
  {
    // Another process's lock is a lock of another open file: the same as a second process.
    auto held = FolderLock::Acquire(o.out, "regard run elsewhere.yaml");
    ASSERT_TRUE(held.ok()) << held.status().ToString();
    auto refused = RunStudy(*study, o);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(
        refused.status().message().find(o.out + ": another regard process is writing into this folder (pid "),
        std::string::npos)
        << refused.status().message();
    EXPECT_NE(refused.status().message().find("regard run elsewhere.yaml"), std::string::npos);
    EXPECT_FALSE(fs::exists(fs::path(o.out) / "participants"));  // nothing written
  }
  EXPECT_TRUE(RunStudy(*study, o).ok());  // released
  // Textures that cannot fit are refused before any participant starts.
  study->pipeline.bake.resolution = 16384;
  study->pipeline.bake.max_memory_bytes = std::uint64_t{8} << 30;
  o.out = (f.dir / "huge").string();
  auto huge = RunStudy(*study, o);
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message().find(": pipeline.textures: "), std::string::npos)
      << huge.status().message();
  EXPECT_NE(huge.status().message().find(" MB, more than the 8589 MB allowed"), std::string::npos)
      << huge.status().message();
  EXPECT_FALSE(fs::exists(fs::path(o.out) / "participants"));
}

// Cuts participant `id`'s recording in half (a transfer that broke off); returns its path.
fs::path TruncatedRecording(const Fixture& f, const std::string& id) {
  const fs::path rec = f.dir / "study" / id / "gazedata.gz";
  auto bytes = ReadWholeFile(rec);
  EXPECT_TRUE(bytes.ok());
  EXPECT_TRUE(bytes.ok() && WriteFileAtomically(rec, bytes->substr(0, bytes->size() / 2)).ok());
  return rec;
}

TEST(RunStudy, ABrokenRecordingFailsItsParticipantOnly) {
  const Fixture f = MakeStudy(2, 10);
  const fs::path rec = TruncatedRecording(f, "novice-01");
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok());
  RunOptions o;
  o.out = (f.dir / "results").string();
  auto r = RunStudy(*study, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->failed, 1u);
  for (const ParticipantOutcome& p : r->participants) {
    if (p.id == "novice-01") {
      EXPECT_FALSE(p.status.ok());
      EXPECT_EQ(p.status.message().rfind("events: " + rec.string() + ":", 0), 0u) << p.status.message();
      // The advice names the study file's key, not the option of a command the run does not take.
      EXPECT_NE(p.status.message().find("use on_malformed: skip in the study file's participant or defaults"),
                std::string::npos)
          << p.status.message();
      EXPECT_EQ(p.status.message().find("--on-malformed"), std::string::npos);
    } else {
      EXPECT_TRUE(p.status.ok()) << p.id << ": " << p.status.ToString();
    }
  }
  // The others' sums are there, the failed participant is in the table as failed.
  EXPECT_TRUE(fs::exists(fs::path(o.out) / "subgroups" / "novices" / "scene_attention.glb"));
  auto table = ReadWholeFile(fs::path(o.out) / "tables" / "participants.csv");
  ASSERT_TRUE(table.ok());
  // Its figures are missing (NA), not zero.
  const std::size_t row = table->find("\nnovice-01,");
  ASSERT_NE(row, std::string::npos) << *table;
  const std::string line = table->substr(row + 1, table->find('\n', row + 1) - row - 1);
  EXPECT_NE(line.find(",failed,NA,NA,NA,NA,NA,NA,events: "), std::string::npos) << line;
  // Strict: the run fails, naming the participant.
  o.strict = true;
  o.jobs = 1;
  auto strict = RunStudy(*study, o);
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.status().message().rfind("novice-01: events: ", 0), 0u) << strict.status().message();
  // What the advice says, said in the study file: the rows before the cut are kept, and it runs.
  auto text = ReadWholeFile(f.sim.study_file);
  ASSERT_TRUE(text.ok());
  ASSERT_TRUE(WriteFileAtomically(f.sim.study_file, *text + "defaults: {on_malformed: skip}\n").ok());
  auto skipping = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(skipping.ok()) << skipping.status().ToString();
  auto kept = RunStudy(*skipping, o);
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  EXPECT_EQ(kept->failed, 0u);
  for (const ParticipantOutcome& p : kept->participants) {
    if (p.id == "novice-01") {
      // The first half: about 11 s of 100 Hz (its calibration, before its analysed part).
      EXPECT_GT(p.samples, 1000u);
      EXPECT_LT(p.samples, 1200u);
    }
  }
}

// Every file under `dir` but locks, by path relative to it, with its bytes.
std::map<std::string, std::string> FilesOf(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const fs::path& f : internal::FilesUnder(dir)) {
    if (f.filename() == FolderLock::kFileName) continue;
    auto bytes = ReadWholeFile(f);
    EXPECT_TRUE(bytes.ok()) << f;
    files[f.lexically_relative(dir).string()] = bytes.ok() ? *bytes : "";
  }
  return files;
}

// The stage runs a workflow makes of a study (each participant's events, then gaze, then bake,
// participant by participant), then the summary alone.
Status RunInStages(const Study& study, const std::string& out) {
  for (const char* stage : kParticipantStages)
    for (const Participant& p : study.participants) {
      RunOptions o;
      o.out = out;
      o.participants = {p.id};
      o.stage = stage;
      auto r = RunStudy(study, o);
      if (!r.ok()) return r.status();
      if (r->participants.size() != 1 || r->participants[0].id != p.id)
        return Internal("a stage run reported other participants than its own");
    }
  RunOptions summary;
  summary.out = out;
  summary.summary_only = true;
  return RunStudy(study, summary).status();
}

TEST(RunStudy, StageRunsAndTheSummaryAloneWriteTheWholeRunsFilesByteForByte) {
  const Fixture f = MakeStudy(2, 10);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  study->renders = false;
  RunOptions whole;
  whole.out = (f.dir / "whole").string();
  ASSERT_TRUE(RunStudy(*study, whole).ok());
  const std::string staged = (f.dir / "staged").string();
  ASSERT_TRUE(RunInStages(*study, staged).ok());
  const auto a = FilesOf(whole.out), b = FilesOf(staged);
  ASSERT_GT(a.size(), 40u);
  std::vector<std::string> differ;
  for (const auto& [name, bytes] : a)
    if (!b.count(name) || b.at(name) != bytes) differ.push_back(name);
  for (const auto& [name, bytes] : b)
    if (!a.count(name)) differ.push_back(name);
  EXPECT_TRUE(differ.empty()) << differ.size() << " files differ, e.g. " << differ.front();
  // Each stage's outcome, with the figures that stage made.
  const nlohmann::json events =
      nlohmann::json::parse(a.at("participants/expert-01/events.outcome.json"), nullptr, false);
  EXPECT_EQ(events["status"], "ok");
  EXPECT_GT(events["samples"].get<int>(), 900);
  const nlohmann::json gaze = nlohmann::json::parse(a.at("participants/expert-01/gaze.outcome.json"));
  EXPECT_GT(gaze["on_object"].get<int>(), 5);
  // A stage run again finds everything unchanged; the summary alone too.
  RunOptions again;
  again.out = staged;
  again.participants = {"novice-02"};
  auto r = RunStudy(*study, again);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->participants[0].events_cached && r->participants[0].gaze_cached &&
              r->participants[0].bake_cached);
  again.participants.clear();
  again.summary_only = true;
  auto s = RunStudy(*study, again);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->summary_cached);
  // The summary alone where no stage ran: every participant failed as not run, naming the job.
  RunOptions bare;
  bare.out = (f.dir / "bare").string();
  bare.summary_only = true;
  auto none = RunStudy(*study, bare);
  ASSERT_TRUE(none.ok()) << none.status().ToString();
  EXPECT_EQ(none->failed, 4u);
  EXPECT_EQ(none->participants[0].status.message(), "events: not run on the current inputs (regard run " +
                                                        study->path +
                                                        " --participant expert-01 --stage events runs it)");
  EXPECT_FALSE(fs::exists(fs::path(bare.out) / "participants"));  // the summary writes there nothing
}

TEST(RunStudy, AStageRunRecordsAFailureThatTheSummaryAloneMarksAsTheWholeRunDoes) {
  const Fixture f = MakeStudy(2, 10);
  const fs::path rec = TruncatedRecording(f, "novice-01");
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok());
  study->renders = false;
  RunOptions whole;
  whole.out = (f.dir / "whole").string();
  auto w = RunStudy(*study, whole);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(w->failed, 1u);
  const std::string staged = (f.dir / "staged").string();
  RunOptions job;
  job.out = staged;
  job.participants = {"novice-01"};
  job.stage = "bake";
  auto failed = RunStudy(*study, job);
  ASSERT_TRUE(failed.ok()) << failed.status().ToString();  // the failure is recorded, not returned
  EXPECT_EQ(failed->failed, 1u);
  auto outcome = ReadWholeFile(fs::path(staged) / "participants" / "novice-01" / "bake.outcome.json");
  ASSERT_TRUE(outcome.ok());
  const nlohmann::json j = nlohmann::json::parse(*outcome);
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["error"].get<std::string>().rfind("events: " + rec.string() + ":", 0), 0u) << j;
  job.strict = true;
  EXPECT_FALSE(RunStudy(*study, job).ok());
  ASSERT_TRUE(RunInStages(*study, staged).ok());
  EXPECT_EQ(FilesOf(whole.out), FilesOf(staged));
  // What a stage run cannot do is the run's error: an unknown participant, stage, or a mixture.
  RunOptions bad;
  bad.out = staged;
  bad.participants = {"novice-1"};
  auto unknown = RunStudy(*study, bad);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("no participant 'novice-1'; did you mean 'novice-01'?"),
            std::string::npos)
      << unknown.status().message();
  bad.participants = {"novice-01"};
  bad.stage = "bak";
  const auto stage = RunStudy(*study, bad);
  EXPECT_EQ(stage.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(stage.status().message(), "--stage: expected events, gaze, bake or report, got 'bak'");
  bad.stage.clear();
  bad.summary_only = true;
  EXPECT_EQ(RunStudy(*study, bad).status().code(), StatusCode::kInvalidArgument);
  // A participant's folder another job holds.
  auto held = FolderLock::Acquire(fs::path(staged) / "participants" / "expert-02", "regard run elsewhere");
  ASSERT_TRUE(held.ok());
  RunOptions locked;
  locked.out = staged;
  locked.participants = {"expert-02"};
  auto refused = RunStudy(*study, locked);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("regard run elsewhere"), std::string::npos)
      << refused.status().message();
}

// Trials from a table (with conditions) for one participant and fixed windows for the other: each
// event is tagged with its trial, the tables hold a row set per trial, and the trials' dwell adds
// up to the participant's.
TEST(RunStudy, TrialsFromATableOrWindowsGiveTablesPerTrialAndCondition) {
  const Fixture f = MakeStudy(1, 10);
  regard::testing::WriteFile(f.dir / "study" / "trials.csv",
                             "participant,trial,condition,start_s,end_s\n"
                             "expert-01,shelf-left,A,11.75,16.75\n"
                             "expert-01,shelf-right,B,16.75,21.7\n"
                             "other,x,A,0,1\n");
  auto text = ReadWholeFile(f.sim.study_file);
  ASSERT_TRUE(text.ok());
  std::string yaml = *text;
  for (const auto& [id, trials] : {std::pair<std::string, std::string>{"expert-01", "{table: trials.csv}"},
                                   {"novice-01", "{window_s: 5}"}}) {
    const std::string anchor = "head_poses: " + id + "/head_poses.csv\n";
    ASSERT_NE(yaml.find(anchor), std::string::npos);
    yaml.insert(yaml.find(anchor) + anchor.size(), "    trials: " + trials + "\n");
  }
  ASSERT_TRUE(WriteFileAtomically(f.sim.study_file, yaml).ok());
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  ASSERT_EQ(study->participants[0].trials.rows.size(), 2u);
  RunOptions o;
  o.out = (f.dir / "results").string();
  auto r = RunStudy(*study, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->failed, 0u) << r->BriefReport();
  // The events know their trials.
  auto events = ReadEventsTsv(fs::path(o.out) / "participants" / "expert-01" / "por.tsv");
  ASSERT_TRUE(events.ok());
  ASSERT_GT(events->size(), 10u);
  std::map<std::string, int> per_trial;
  for (const ViewingEvent& e : *events) {
    ++per_trial[e.trial + "/" + e.condition];
    EXPECT_GE(ToSeconds(e.start - events->front().start), 0);
  }
  EXPECT_EQ(per_trial.size(), 2u);
  EXPECT_GT(per_trial["shelf-left/A"], 3);
  EXPECT_GT(per_trial["shelf-right/B"], 3);
  // tables/trials.csv: each trial, its span and analysed part, and its dwell.
  std::ifstream in(fs::path(o.out) / "tables" / "trials.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "participant,trial,condition,start_s,end_s,analysed_s,fixations,dwell_s");
  std::map<std::string, double> trial_dwell;
  std::vector<std::string> names;
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    ASSERT_EQ(c.size(), 8u) << line;
    names.push_back(c[0] + "/" + c[1] + "/" + c[2]);
    trial_dwell[c[0]] += std::stod(c[7]);
    if (c[1] == "shelf-left") {
      EXPECT_EQ(c[3], "11.75");
      EXPECT_EQ(c[4], "16.75");
      EXPECT_NEAR(std::stod(c[5]), 5.0, 1e-9);
    }
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"expert-01/shelf-left/A", "expert-01/shelf-right/B", "novice-01/1/",
                                      "novice-01/2/", "novice-01/3/", "novice-01/4/", "novice-01/5/"}));
  // objects.csv: a row set per trial, zeros included; their dwell adds up to the participant's.
  std::ifstream objects(fs::path(o.out) / "tables" / "objects.csv");
  std::getline(objects, line);
  ASSERT_EQ(line, "participant,trial,condition,object,measure,value");
  std::map<std::string, std::set<std::string>> objects_per_trial;
  std::map<std::string, double> object_dwell;
  while (std::getline(objects, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    ASSERT_EQ(c.size(), 6u) << line;
    objects_per_trial[c[0] + "/" + c[1] + "/" + c[2]].insert(c[3]);
    if (c[4] == "dwell_s") object_dwell[c[0]] += std::stod(c[5]);
  }
  EXPECT_EQ(objects_per_trial.size(), 7u);
  EXPECT_EQ(objects_per_trial["expert-01/shelf-left/A"], objects_per_trial["novice-01/1/"]);
  for (const std::string id : {"expert-01", "novice-01"}) {
    EXPECT_GT(trial_dwell[id], 1.0) << id;
    EXPECT_NEAR(trial_dwell[id], object_dwell[id], 1e-6) << id;
  }
  // Per-trial textures on request: only the bakes run again, and each trial's attention adds up to
  // the participant's.
  ASSERT_TRUE(WriteFileAtomically(f.sim.study_file, yaml + "outputs: {trial_textures: true}\n").ok());
  auto with_trials = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(with_trials.ok()) << with_trials.status().ToString();
  std::map<std::string, int> ran;
  o.progress = [&](const std::string& stage, const std::string&, std::size_t, std::size_t, bool cached) {
    if (!cached) ++ran[stage];
  };
  ASSERT_TRUE(RunStudy(*with_trials, o).ok());
  EXPECT_EQ(ran["events"], 0);
  EXPECT_EQ(ran["gaze"], 0);
  EXPECT_EQ(ran["bake"], 2);
  const fs::path att = fs::path(o.out) / "participants" / "expert-01" / "attention";
  double whole = 0, trials_sum = 0;
  for (const auto& file : fs::directory_iterator(att))
    if (file.path().extension() == ".exr") {
      auto e = heatmap::ReadAttentionExr(file.path().string());
      ASSERT_TRUE(e.ok());
      for (float v : e->values) whole += v;
      for (const char* trial : {"shelf-left", "shelf-right"}) {
        const fs::path part = att / "trials" / trial / file.path().filename();
        if (!fs::exists(part)) continue;
        auto t = heatmap::ReadAttentionExr(part.string());
        ASSERT_TRUE(t.ok());
        for (float v : t->values) trials_sum += v;
      }
    }
  EXPECT_GT(whole, 0);
  EXPECT_NEAR(trials_sum, whole, 1e-4 * whole);
  // A table without a row for a participant, and a trial named twice, are named before anything runs.
  regard::testing::WriteFile(f.dir / "study" / "trials.csv",
                             "participant,trial,start_s,end_s\nnovice-01,a,0,1\nnovice-01,a,2,3\n");
  auto twice = LoadStudy(f.sim.study_file);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find(
                "participants[0].trials.table: " + (f.dir / "study" / "trials.csv").string() +
                ":3: participant 'novice-01' has trial 'a' twice"),
            std::string::npos)
      << twice.status().message();
  regard::testing::WriteFile(f.dir / "study" / "trials.csv",
                             "participant,trial,start_s,end_s\nnovice-01,a,0,1\n");
  auto none = LoadStudy(f.sim.study_file);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("has no row for participant 'expert-01'"), std::string::npos)
      << none.status().message();
}

// A within-subject design from the simulator: trials of 5 s take conditions A and B in turn, and
// in B everyone prefers jars. Each condition is baked per participant, and the comparison within
// participants (condition labels swapped inside each) finds the planted effect.
TEST(RunStudy, AWithinSubjectComparisonFindsThePlantedConditionEffect) {
  StudySimulationOptions o;
  o.seed = 5;
  o.duration_s = 20;
  for (SimulatedGroup& g : o.groups) g.participants = 3;
  o.conditions = {{"A", "", 4.0}, {"B", "jar", 12.0}};
  const Fixture f = MakeStudy(o);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  ASSERT_EQ(study->comparisons.size(), 2u);
  ASSERT_TRUE(study->comparisons[1].within());
  RunOptions ro;
  ro.out = (f.dir / "results").string();
  auto r = RunStudy(*study, ro);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->failed, 0u) << r->BriefReport();
  // Each participant's attention in each condition.
  const fs::path att = fs::path(ro.out) / "participants" / "expert-01" / "attention";
  EXPECT_TRUE(fs::is_directory(att / "conditions" / "A"));
  EXPECT_TRUE(fs::is_directory(att / "conditions" / "B"));
  // The comparison: six participants, all 64 swaps; the planted effect shows in where in the scene
  // attention went (the objects row) and on the jars.
  auto run = ReadWholeFile(fs::path(ro.out) / "run.json");
  ASSERT_TRUE(run.ok());
  const nlohmann::json j = nlohmann::json::parse(*run);
  nlohmann::json within;
  for (const nlohmann::json& c : j["comparisons"])
    if (c["kind"] == "within") within = c;
  ASSERT_FALSE(within.is_null()) << j["comparisons"].dump();
  EXPECT_EQ(within["comparison"], "A-vs-B");
  EXPECT_EQ(within["viewers_a"], 6);
  EXPECT_EQ(within["exact"], true);
  EXPECT_EQ(within["permutations"], 64);
  double p_objects = 1;
  for (const nlohmann::json& row : within["objects"])
    if (row["object"] == "objects") p_objects = row["p_js"];
  std::printf("within-subject comparison, objects row: p = %.4f\n", p_objects);
  EXPECT_LT(p_objects, 0.05);
  // The same participants' dwell on jars, per condition: higher in B for every one of them.
  std::map<std::string, std::map<std::string, double>> jar;  // participant -> condition -> dwell
  std::ifstream in(fs::path(ro.out) / "tables" / "objects.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    if (c.size() == 6 && c[4] == "dwell_s" && c[3].find("_jar") != std::string::npos)
      jar[c[0]][c[2]] += std::stod(c[5]);
  }
  ASSERT_EQ(jar.size(), 6u);
  for (const auto& [who, by] : jar) EXPECT_GT(by.at("B"), by.at("A")) << who;
  // Each subgroup's sums per condition, and its members' measures per condition: the experts'
  // mean dwell on jars is higher in B, and it is the mean of the members' own (objects.csv).
  EXPECT_TRUE(fs::is_directory(fs::path(ro.out) / "subgroups" / "experts" / "conditions" / "B"));
  std::ifstream sub(fs::path(ro.out) / "tables" / "subgroup_objects.csv");
  std::getline(sub, line);
  EXPECT_EQ(line, "subgroup,condition,object,measure,n,mean,sd");
  std::map<std::string, double> expert_jar;  // condition -> sum over jars of the mean dwell
  while (std::getline(sub, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    ASSERT_EQ(c.size(), 7u) << line;
    if (c[0] == "experts" && c[3] == "dwell_s" && c[2].find("_jar") != std::string::npos) {
      EXPECT_EQ(c[4], "3") << line;
      expert_jar[c[1]] += std::stod(c[5]);
    }
  }
  double from_members_b = 0;
  for (const auto& [who, by] : jar)
    if (who.rfind("expert", 0) == 0) from_members_b += by.at("B") / 3;
  EXPECT_GT(expert_jar["B"], expert_jar["A"]);
  EXPECT_NEAR(expert_jar["B"], from_members_b, 1e-6);
  // The report says what was tested.
  auto page = ReadWholeFile(fs::path(ro.out) / "comparisons" / "A-vs-B" / "report.html");
  ASSERT_TRUE(page.ok());
  EXPECT_NE(page->find("Exact within-subject permutation test: all 64 ways of swapping the 6 participants"),
            std::string::npos);
  // Each condition's mean, beside the difference.
  std::size_t pngs = 0;
  for (const char* side : {"A", "B"})
    for (const auto& file : fs::directory_iterator(fs::path(ro.out) / "comparisons" / "A-vs-B" / side))
      pngs += file.path().extension() == ".png";
  EXPECT_GE(pngs, 2u * 20u);  // every target, in both
}

// participants[].object_poses: a node tracked away from where the scene has it gets no look of
// that participant's, and only that participant's gaze and bake run again.
TEST(RunStudy, ObjectPosesMoveTheirNodesForTheirParticipantOnly) {
  const Fixture f = MakeStudy(1, 10);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  RunOptions o;
  o.out = (f.dir / "results").string();
  o.jobs = 1;
  ASSERT_TRUE(RunStudy(*study, o).ok());
  const auto before = DwellTable(o.out);
  const std::map<std::string, double>& novice = before.at("novice-01");
  const auto most = std::max_element(novice.begin(), novice.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  ASSERT_GT(most->second, 0.5) << most->first;
  const std::string moved = most->first;
  auto text = ReadWholeFile(f.sim.study_file);
  ASSERT_TRUE(text.ok());
  std::string yaml = *text;
  const std::string anchor = "head_poses: novice-01/head_poses.csv\n";
  ASSERT_NE(yaml.find(anchor), std::string::npos) << yaml;
  yaml.insert(yaml.find(anchor) + anchor.size(), "    object_poses: novice-01/objects.csv\n");
  std::string poses = "time_s,node,px,py,pz,qx,qy,qz,qw\n";
  for (const char* t : {"0", "1000"}) poses += std::string(t) + "," + moved + ",0,-100,0,0,0,0,1\n";
  regard::testing::WriteFile(f.dir / "study" / "novice-01" / "objects.csv", poses);
  ASSERT_TRUE(WriteFileAtomically(f.sim.study_file, yaml).ok());
  auto tracked = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(tracked.ok()) << tracked.status().ToString();
  std::map<std::string, std::set<std::string>> ran;
  o.progress = [&](const std::string& stage, const std::string& who, std::size_t, std::size_t, bool cached) {
    if (!cached) ran[stage].insert(who);
  };
  auto r = RunStudy(*tracked, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->failed, 0u);
  EXPECT_EQ(ran["events"].size(), 0u);
  EXPECT_EQ(ran["gaze"], std::set<std::string>{"novice-01"});
  EXPECT_EQ(ran["bake"], std::set<std::string>{"novice-01"});
  const auto after = DwellTable(o.out);
  EXPECT_EQ(after.at("novice-01").at(moved), 0.0);
  for (const auto& [object, dwell] : before.at("expert-01"))
    EXPECT_EQ(after.at("expert-01").at(object), dwell) << object;
  EXPECT_FALSE(fs::exists(fs::path(o.out) / "participants" / "novice-01" / "attention" / (moved + ".exr")));
}

// Head poses measured in a tracker's frame, with the registration that brings them into the
// scene's (scene.registration): the same points of regard, to round-off, as the poses given in the
// scene's frame.
TEST(RunStudy, HeadPosesInATrackersFrameWithTheirRegistrationGiveTheSameResults) {
  const Fixture f = MakeStudy(1, 5);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok());
  study->renders = false;
  RunOptions o;
  o.out = (f.dir / "in_world").string();
  ASSERT_TRUE(RunStudy(*study, o).ok());
  // world_from_tracker: 30° about +Y and a shift; each pose file rewritten as tracker_from_head.
  scene::WorldFromTracker w;
  w.rigid = {glm::angleAxis(DegToRad(30.0), Vec3d(0, 1, 0)), Vec3d(1.5, 0.2, -3.0)};
  const Rigid3d tracker_from_world = w.rigid.Inverse();
  for (Participant& p : study->participants) {
    auto text = ReadWholeFile(p.head_poses);
    ASSERT_TRUE(text.ok());
    std::stringstream in(*text), out;
    std::string line;
    std::getline(in, line);
    out << line << "\n";
    while (std::getline(in, line)) {
      double t, px, py, pz, qx, qy, qz, qw;
      char node[32];
      ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%31[^,],%lf,%lf,%lf,%lf,%lf,%lf,%lf", &t, node, &px, &py, &pz,
                            &qx, &qy, &qz, &qw),
                9);
      const Rigid3d pose = tracker_from_world * Rigid3d{Quatd(qw, qx, qy, qz), Vec3d(px, py, pz)};
      char row[256];
      std::snprintf(row, sizeof row, "%.6f,%s,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f\n", t, node,
                    pose.translation.x, pose.translation.y, pose.translation.z, pose.rotation.x,
                    pose.rotation.y, pose.rotation.z, pose.rotation.w);
      out << row;
    }
    p.head_poses = (f.dir / (p.id + "_tracker.csv")).string();
    ASSERT_TRUE(WriteFileAtomically(p.head_poses, out.str()).ok());
  }
  scene::Registration reg;
  reg.world_from_tracker = w;
  study->registration = (f.dir / "world_from_tracker.json").string();
  ASSERT_TRUE(scene::WriteRegistration(reg, study->registration).ok());
  o.out = (f.dir / "in_tracker").string();
  ASSERT_TRUE(RunStudy(*study, o).ok());
  const auto a = DwellTable(f.dir / "in_world"), b = DwellTable(f.dir / "in_tracker");
  ASSERT_EQ(a.size(), 2u);
  double total = 0;
  for (const auto& [who, objects] : a)
    for (const auto& [object, s] : objects) {
      EXPECT_NEAR(b.at(who).at(object), s, 1e-6) << who << " " << object;
      total += s;
    }
  EXPECT_GT(total, 1.0);
  // Without the registration the same poses land elsewhere.
  study->registration.clear();
  o.out = (f.dir / "unregistered").string();
  ASSERT_TRUE(RunStudy(*study, o).ok());
  const auto c = DwellTable(f.dir / "unregistered");
  double moved = 0;
  for (const auto& [who, objects] : a)
    for (const auto& [object, s] : objects)
      moved += std::abs((c.count(who) && c.at(who).count(object) ? c.at(who).at(object) : 0) - s);
  EXPECT_GT(moved, 0.5);
}

// A participant whose textures cannot be read back at the summary (a file cut behind a record that
// still vouches for it) fails alone: the others' results are written, and the next run looks again.
TEST(RunStudy, ATextureTheSummaryCannotReadFailsItsParticipantOnly) {
  const Fixture f = MakeStudy(1, 5);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok());
  study->renders = false;
  RunOptions o;
  o.out = (f.dir / "results").string();
  ASSERT_TRUE(RunStudy(*study, o).ok());
  const fs::path p = fs::path(o.out) / "participants" / "expert-01";
  fs::path exr;
  for (const fs::path& t : fs::directory_iterator(p / "attention"))
    if (t.extension() == ".exr") exr = t;
  ASSERT_FALSE(exr.empty());
  auto bytes = ReadWholeFile(exr);
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(WriteFileAtomically(exr, bytes->substr(0, bytes->size() / 3)).ok());
  auto record = ReadWholeFile(p / "bake.key");
  ASSERT_TRUE(record.ok());
  ASSERT_TRUE(
      internal::WriteStageRecord(p / "bake.key", record->substr(0, record->find('\n')), p, {p / "attention"})
          .ok());
  fs::remove(fs::path(o.out) / "summary.key");
  for (int run = 0; run < 2; ++run) {
    SCOPED_TRACE(run);
    auto r = RunStudy(*study, o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_FALSE(r->summary_cached);
    EXPECT_EQ(r->failed, 1u);
    for (const ParticipantOutcome& po : r->participants) {
      if (po.id != "expert-01") {
        EXPECT_TRUE(po.status.ok()) << po.id << ": " << po.status.ToString();
        continue;
      }
      EXPECT_EQ(po.status.message().rfind("summary: " + exr.string() + ": ", 0), 0u) << po.status.message();
    }
    auto table = ReadWholeFile(fs::path(o.out) / "tables" / "participants.csv");
    ASSERT_TRUE(table.ok());
    EXPECT_NE(table->find("expert-01,"), std::string::npos);
    EXPECT_NE(table->find(",failed,"), std::string::npos) << *table;
    auto index = ReadWholeFile(fs::path(o.out) / "index.html");
    ASSERT_TRUE(index.ok());
    EXPECT_NE(index->find("1 of 2 participants done"), std::string::npos);
    EXPECT_FALSE(fs::exists(fs::path(o.out) / "summary.key"));
  }
}

// The same study on the gl baker: the subgroups' sums agree with the cpu baker's (both with depth
// maps) texel by texel, to the 1 % that depth maps keep against exact rays.
TEST(RunStudy, TheGlBakerGivesTheSameSums) {
  const Fixture f = MakeStudy(1, 8);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  study->pipeline.bake.visibility = heatmap::Visibility::kShadowMap;
  RunOptions o;
  o.out = (f.dir / "cpu").string();
  ASSERT_TRUE(RunStudy(*study, o).ok());
  study->pipeline.backend = heatmap::Backend::kGl;
  o.out = (f.dir / "gl").string();
  auto r = RunStudy(*study, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->failed, 0u) << r->BriefReport();
  double num = 0, den = 0;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(f.dir) / "cpu" / "subgroups" / "all")) {
    if (entry.path().extension() != ".exr") continue;
    auto a = heatmap::ReadAttentionExr(entry.path().string());
    auto b = heatmap::ReadAttentionExr(
        (fs::path(f.dir) / "gl" / "subgroups" / "all" / entry.path().filename()).string());
    ASSERT_TRUE(a.ok() && b.ok()) << entry.path();
    for (std::size_t k = 0; k < a->values.size(); ++k)
      num += std::abs(a->values[k] - b->values[k]), den += a->values[k];
    ++files;
  }
  EXPECT_EQ(files, 20);
  ASSERT_GT(den, 0);
  EXPECT_LT(num / den, 0.01);
  fs::path exr;
  for (const auto& entry :
       fs::directory_iterator(fs::path(f.dir) / "gl" / "participants" / "expert-01" / "attention"))
    if (entry.path().extension() == ".exr") exr = entry.path();
  auto e = heatmap::ReadAttentionExr(exr.string());
  ASSERT_TRUE(e.ok()) << exr;
  EXPECT_EQ(e->metadata.at("baker").rfind("gl (", 0), 0u);
}

// The real HTC Vive Pro Eye trials of EyeDentify3D (SRanipal logs with head poses; one trial in a
// 360° video, two with a 2D video) as a study on the sphere the video is shown on.
TEST(RunStudy, RealViveTrialsOnAVideoSphere) {
  REGARD_DATA_OR_SKIP(vr, "eyedentify3d/HTC_Vive_Pro/TESTNA01_360VR_Fist3.csv");
  const fs::path dir = regard::testing::TempDir(), data = vr.parent_path();
  scene::VideoSphereOptions vo;
  vo.radius_m = 10;
  vo.centre = Vec3d(1.0, 1.2, -0.5);  // about the trials' mean head position
  ASSERT_TRUE(scene::WriteVideoSphere(vo, (dir / "sphere.glb").string()).ok());
  std::string y = "scene: {file: sphere.glb, targets: [video]}\nparticipants:\n";
  const std::vector<std::pair<std::string, std::string>> trials = {
      {"TESTNA01-360VR", "TESTNA01_360VR_Fist3.csv"},
      {"TESTNA01-2D", "TESTNA01_2D_Fist3.csv"},
      {"TESTNA05-2D", "TESTNA05_2D_Spread7.csv"}};
  for (const auto& [id, file] : trials)
    y += "  - {id: " + id +
         ", attributes: {condition: " + (id.find("360") != std::string::npos ? "360VR" : "2D") +
         "}, recording: " + (data / file).string() + "}\n";
  y += "pipeline: {fixations: {preset: vr-idt}, textures: {resolution: 256}}\n"
       "subgroups: {video360: condition == \"360VR\", video2d: condition == \"2D\"}\n"
       "comparisons: [[video360, video2d]]\nstatistics: {permutations: 20}\n";
  regard::testing::WriteFile(dir / "vive.yaml", y);
  auto study = LoadStudy((dir / "vive.yaml").string());
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  RunOptions o;
  o.out = (dir / "results").string();
  auto r = RunStudy(*study, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->failed, 0u) << r->BriefReport();
  // The sphere surrounds the viewer: every fixation lands on it, 10 m out (less the facets' sag,
  // 10 · cos²(π/96), and the head's offset from the centre, under 0.5 m).
  std::vector<double> mean_azimuth;
  for (const ParticipantOutcome& p : r->participants) {
    EXPECT_GE(p.fixations, 5u) << p.id;
    EXPECT_EQ(p.located, p.fixations) << p.id;
    EXPECT_EQ(p.on_object, p.fixations) << p.id;
    EXPECT_EQ(p.back_face, 0u) << p.id;  // the inward sphere's front faces the viewer
    auto events = ReadEventsTsv(fs::path(o.out) / "participants" / p.id / "por.tsv");
    ASSERT_TRUE(events.ok());
    double s = 0, c = 0;
    for (const ViewingEvent& e : *events) {
      if (e.type != EventKind::kFixation) continue;
      ASSERT_TRUE(e.point_of_regard.has_value());
      const Vec3d d = *e.point_of_regard - vo.centre;
      EXPECT_NEAR(glm::length(d), 10.0, 0.55) << p.id;
      const double az = std::atan2(d.x, -d.z);
      s += std::sin(az), c += std::cos(az);
    }
    mean_azimuth.push_back(RadToDeg(std::atan2(s, c)));
  }
  // What the trials show: both 2D trials look the same way (the video's screen), within 3° (measured:
  // −10.3° and −9.9°), and the 360° trial elsewhere (−40.0°).
  EXPECT_NEAR(mean_azimuth[1], mean_azimuth[2], 3.0);
  EXPECT_GT(std::abs(mean_azimuth[0] - mean_azimuth[1]), 20.0);
  // The comparison ran, with 1 against 2 viewers: only 3 splits, so the test is exact and p is a
  // third, two thirds or 1.
  const double p = Similarity(o.out, "scene", "p_js");
  EXPECT_GE(p, 1.0 / 3.0 - 1e-9);
  EXPECT_NEAR(3 * p, std::round(3 * p), 1e-9) << p;
  EXPECT_TRUE(fs::exists(fs::path(o.out) / "subgroups" / "video2d" / "video.exr"));
  auto run = ReadWholeFile(fs::path(o.out) / "run.json");
  ASSERT_TRUE(run.ok());
  const nlohmann::json warnings = nlohmann::json::parse(*run)["scene_warnings"];
  EXPECT_TRUE(warnings.is_array()) << warnings;
  // The sphere has no zero-area triangles at its poles (they are left out when it is built).
  EXPECT_EQ(warnings, nlohmann::json::array());
}

// Pearson's correlation of two textures' texels.
double Correlation(const std::vector<float>& a, const std::vector<float>& b) {
  double ma = 0, mb = 0;
  for (std::size_t k = 0; k < a.size(); ++k) ma += a[k], mb += b[k];
  ma /= static_cast<double>(a.size()), mb /= static_cast<double>(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    sab += (a[k] - ma) * (b[k] - mb), saa += (a[k] - ma) * (a[k] - ma), sbb += (b[k] - mb) * (b[k] - mb);
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;
}

// Mobile eye tracking without motion capture: each simulated wearer's scene camera filmed the
// printed markers around the shelf along the planted head path; the head poses tracked from those
// videos (head_poses: {from: markers}) give the Attention Textures of the true poses.
TEST(RunStudy, HeadPosesTrackedFromMarkersGiveTheTexturesOfTheTruePoses) {
  StudySimulationOptions so;
  so.seed = 5;
  so.duration_s = 5;
  so.calibrate = false;
  for (SimulatedGroup& g : so.groups) g.participants = 1;
  const Fixture f = MakeStudy(so);
  auto study = LoadStudy(f.sim.study_file);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  study->renders = false;
  // Fixations found on the eye-in-head gaze, so that both runs cut the same fixations and the
  // textures differ only where the head pose puts each one. (Detected on the world-frame gaze, a
  // fixation at the velocity threshold splits under a change of a few hundredths of a degree in
  // the head's rotation, and the halves' mean points of regard move by centimetres: that is the
  // detector's sensitivity, not the pose's error.)
  study->pipeline.fixation_frame = "head";
  study->pipeline.detector.angles.frame = GazeFrame::kHead;
  RunOptions o;
  o.out = (f.dir / "true_poses").string();
  auto truth = RunStudy(*study, o);
  ASSERT_TRUE(truth.ok() && truth->failed == 0)
      << (truth.ok() ? truth->BriefReport() : truth.status().ToString());
  // 15 cm markers on the walls either side of the bay and above it, 10 cm ones on its base.
  std::string yaml = "markers:\n";
  int id = 0;
  const auto add = [&](double x, double y, double side) {
    yaml += "  - {family: apriltag36h11, id: " + std::to_string(id++) + ", centre: [" + ExactText(x) + ", " +
            ExactText(y) + ", 0.01], normal: [0, 0, 1], up: [0, 1, 0], side_m: " + ExactText(side) + "}\n";
  };
  for (double y : {0.3, 0.9, 1.5}) add(-0.12, y, 0.15), add(1.12, y, 0.15);
  for (double x : {0.15, 0.5, 0.85}) add(x, 2.1, 0.15);
  for (double x : {0.25, 0.75}) add(x, 0.06, 0.1);
  ASSERT_TRUE(WriteFileAtomically(f.dir / "markers.yaml", yaml).ok());
  auto map = tracking::ReadMarkerMap((f.dir / "markers.yaml").string());
  ASSERT_TRUE(map.ok()) << map.status().message();
  tracking::CameraIntrinsics cam;  // 85° across
  cam.width = 1280, cam.height = 720, cam.fx = cam.fy = 700, cam.cx = 639.5, cam.cy = 359.5;
  ASSERT_TRUE(WriteFileAtomically(f.dir / "camera.yaml", tracking::CameraIntrinsicsYaml(cam)).ok());
  for (Participant& p : study->participants) {
    auto poses = scene::ReadPoseFile(p.head_poses, {});
    ASSERT_TRUE(poses.ok()) << poses.status().message();
    const std::vector<PoseSample> head = scene::ToPoseSamples(poses->at("head"));
    std::vector<Rigid3d> frames;
    for (int i = 0;; ++i) {
      const std::optional<Rigid3d> at = HeadPoseAt(head, FromSeconds(i / 30.0));
      if (!at) break;
      frames.push_back(*at * tracking::HeadFromCamera());
    }
    ASSERT_GT(frames.size(), 100u);
    const fs::path video = f.dir / (p.id + "_scene.mkv");
    ASSERT_TRUE(tracking::WriteMarkerVideo(video.string(), *map, cam, frames, 30).ok());
    MarkerHeadPoses m;
    m.video = video.string(), m.intrinsics = (f.dir / "camera.yaml").string();
    m.markers = (f.dir / "markers.yaml").string();
    p.head_from_markers = m;
    p.head_poses.clear();
  }
  o.out = (f.dir / "tracked").string();
  auto tracked = RunStudy(*study, o);
  ASSERT_TRUE(tracked.ok()) << tracked.status().ToString();
  ASSERT_EQ(tracked->failed, 0u) << tracked->BriefReport();
  for (const ParticipantOutcome& p : tracked->participants) {
    EXPECT_FALSE(p.markers_cached);
    EXPECT_GE(static_cast<double>(p.posed_frames), 0.9 * static_cast<double>(p.video_frames)) << p.id;
    std::printf("%s: %zu of %zu frames posed\n", p.id.c_str(), p.posed_frames, p.video_frames);
  }
  int targets = 0;
  double worst = 1;
  for (const auto& entry : fs::directory_iterator(f.dir / "true_poses" / "subgroups" / "all")) {
    if (entry.path().extension() != ".exr") continue;
    auto a = heatmap::ReadAttentionExr(entry.path().string());
    auto b = heatmap::ReadAttentionExr(
        (f.dir / "tracked" / "subgroups" / "all" / entry.path().filename()).string());
    ASSERT_TRUE(a.ok() && b.ok()) << entry.path();
    double sum = 0;
    for (float v : a->values) sum += v;
    if (sum <= 0) continue;  // a product nobody looked at
    const double cc = Correlation(a->values, b->values);
    double sum_b = 0;
    for (float v : b->values) sum_b += v;
    std::printf("%-24s CC %.4f  (texel sums %.3f tracked, %.3f true)\n", entry.path().stem().string().c_str(),
                cc, sum_b, sum);
    worst = std::min(worst, cc);
    ++targets;
    EXPECT_GE(cc, 0.98) << entry.path().filename();
  }
  EXPECT_GE(targets, 5);
  std::printf("%d targets looked at, worst CC %.4f\n", targets, worst);
  // A second run finds the tracking unchanged.
  auto again = RunStudy(*study, o);
  ASSERT_TRUE(again.ok());
  for (const ParticipantOutcome& p : again->participants) {
    EXPECT_TRUE(p.markers_cached) << p.id;
    EXPECT_GT(p.posed_frames, 100u);
  }
}

}  // namespace
}  // namespace regard::studies
