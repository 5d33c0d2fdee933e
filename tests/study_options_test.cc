// Everything the command line can do, a study file can do: every option of regard events, gaze,
// calibrate, bake and track-markers has a study-file key (or a reason the run sets it itself). Each key is read,
// reaches the run's cache keys (a changed setting reruns what depends on it), and is documented in
// docs/study-file.md. An option added to a command without a key fails here.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "regard/studies/study.h"
#include "regard/testing/support.h"

namespace {

namespace fs = std::filesystem;

struct Row {
  std::string command, option;
  // The study-file key (participants[].x: a participant's, or defaults'), and a value that is not
  // the default; or no key, and `value` says why the run needs none.
  std::string key, value;
  // Whether the key changes the run's stage settings (SettingsOf). The scene's file and resource
  // folders reach the cache keys as the scene's bytes instead; the registration as the bytes of
  // the pose files it applies to; a memory limit changes no result.
  bool changes = true;
};

std::vector<Row> Table() {
  std::vector<Row> rows;
  auto reader = [&](const std::string& c) {
    rows.push_back({c, "--format", "participants[].format", "tobii-g3"});
    rows.push_back({c, "--mapping", "participants[].mapping", "map.yaml"});
    rows.push_back({c, "--format-file", "participants[].mapping", "map.yaml"});
    rows.push_back({c, "--screen", "participants[].screen",
                    "{width_m: 0.5, height_m: 0.3, width_px: 1920, height_px: 1080, distance_m: 0.6}"});
    rows.push_back({c, "--min-confidence", "participants[].min_confidence", "0.8"});
    rows.push_back({c, "--on-malformed", "participants[].on_malformed", "skip"});
    rows.push_back({c, "--non-monotonic", "participants[].non_monotonic", "repair"});
    rows.push_back({c, "--duplicates", "participants[].duplicates", "error"});
    rows.push_back({c, "--clock-jumps", "participants[].clock_jumps", "error"});
    rows.push_back({c, "--help", "", "not a setting"});
  };
  auto poses = [&](const std::string& c) {
    rows.push_back({c, "--head-poses", "participants[].head_poses", "poses.csv"});
    rows.push_back({c, "--pupil-marker-size-m", "participants[].pupil_marker_size_m", "0.05"});
    rows.push_back({c, "--registration", "scene.registration", "reg.json", false});
  };
  auto scene = [&](const std::string& c) {
    rows.push_back({c, "--scene", "scene.file", "other.glb", false});
    rows.push_back({c, "--resource-folder", "scene.resources", "res", false});
    rows.push_back({c, "--targets", "scene.targets", "[product_*]"});
    rows.push_back({c, "--object-poses", "participants[].object_poses", "poses.csv"});
    rows.push_back({c, "--animation-start-s", "participants[].animation_start_s", "2"});
    rows.push_back({c, "--loop", "scene.loop_animations", "true"});
  };
  reader("events");
  rows.push_back({"events", "--method", "pipeline.fixations.method", "idt"});
  rows.push_back({"events", "--preset", "pipeline.fixations.preset", "pupil-3d"});
  rows.push_back({"events", "--set", "pipeline.fixations.options", "{threshold_deg_s: 50}"});
  rows.push_back({"events", "--frame", "pipeline.fixations.frame", "head"});
  rows.push_back({"events", "--eyes", "pipeline.fixations.eyes", "left"});
  rows.push_back({"events", "--ignore-vendor-blinks", "pipeline.fixations.vendor_blinks", "false"});
  rows.push_back({"events", "--out", "", "the run writes participants/<id>/events.tsv"});

  reader("gaze");
  poses("gaze");
  scene("gaze");
  rows.push_back({"gaze", "--method", "pipeline.gaze.method", "vergence"});
  rows.push_back({"gaze", "--calibration", "participants[].calibration", "cal.json"});
  rows.push_back({"gaze", "--head-pose-offset-ms", "participants[].head_pose_offset_ms", "5"});
  rows.push_back({"gaze", "--head-pose-drift-ppm", "participants[].head_pose_drift_ppm", "20"});
  rows.push_back({"gaze", "--head-fixed", "participants[].head_fixed", "true"});
  rows.push_back({"gaze", "--cone-deg", "pipeline.gaze.cone_deg", "2"});
  rows.push_back({"gaze", "--eye", "pipeline.gaze.eye", "left"});
  rows.push_back({"gaze", "--max-depth-m", "pipeline.gaze.max_depth_m", "5"});
  rows.push_back({"gaze", "--precision-deg", "pipeline.gaze.precision_deg", "1"});
  rows.push_back({"gaze", "--out", "", "the run writes participants/<id>/por.tsv"});
  rows.push_back({"gaze", "--json", "", "regard run --json, and run.json"});

  reader("calibrate");
  poses("calibrate");
  rows.push_back({"calibrate", "--targets", "participants[].calibration_targets", "targets.csv"});
  rows.push_back({"calibrate", "--targets-frame", "pipeline.calibration.targets_frame", "head"});
  rows.push_back({"calibrate", "--fit-positions", "pipeline.calibration.fit_positions", "true"});
  rows.push_back({"calibrate", "--position-prior-mm", "pipeline.calibration.position_prior_mm", "2"});
  rows.push_back({"calibrate", "--fit-depth", "pipeline.calibration.fit_depth", "true"});
  rows.push_back({"calibrate", "--robust-loss-deg", "pipeline.calibration.robust_loss_deg", "2"});
  rows.push_back({"calibrate", "--skip-ms", "pipeline.calibration.skip_ms", "100"});
  rows.push_back({"calibrate", "--out", "", "the run writes participants/<id>/calibration.json"});

  scene("bake");
  rows.push_back({"bake", "--registration", "scene.registration", "reg.json", false});
  rows.push_back({"bake", "--share-instances", "scene.share_instances", "true"});
  rows.push_back({"bake", "--resolution", "pipeline.textures.resolution", "256"});
  rows.push_back({"bake", "--near-m", "pipeline.textures.near_m", "1"});
  rows.push_back({"bake", "--max-resolution", "pipeline.textures.max_resolution", "1024"});
  rows.push_back({"bake", "--max-memory", "pipeline.baker.max_memory_gb", "4", false});
  rows.push_back({"bake", "--theta-deg", "pipeline.attention.theta_deg", "2"});
  rows.push_back({"bake", "--cutoff-sigmas", "pipeline.attention.cutoff_sigmas", "2"});
  rows.push_back({"bake", "--along-depth", "pipeline.attention.along_depth", "true"});
  rows.push_back({"bake", "--kernel", "pipeline.attention.kernel", "cone"});
  rows.push_back({"bake", "--backend", "pipeline.baker.backend", "auto"});
  rows.push_back({"bake", "--visibility", "pipeline.baker.visibility", "shadowmap"});
  rows.push_back({"bake", "--shadow-map-resolution", "pipeline.baker.shadow_map_resolution", "128"});
  rows.push_back({"bake", "--colormap", "pipeline.colors.colormap", "inferno"});
  rows.push_back({"bake", "--scale", "pipeline.colors.scale", "percentile"});
  rows.push_back({"bake", "--percentile", "pipeline.colors.percentile", "90"});
  rows.push_back({"bake", "--absolute-s", "pipeline.colors.absolute_s", "5"});
  rows.push_back({"bake", "--events", "", "each participant's own points of regard (participants/<id>/por.tsv)"});
  rows.push_back({"bake", "--per-viewer", "", "every participant's textures are written (participants/<id>/attention/)"});
  rows.push_back({"bake", "--viewer-ids", "", "the viewers are the participants, named by participants[].id"});
  rows.push_back({"bake", "--jobs", "", "regard run --jobs: each bake gets the cores the participants side by side leave"});
  rows.push_back({"bake", "--out", "", "the run writes participants/<id>/attention/, subgroups/ and comparisons/"});
  rows.push_back({"bake", "--json", "", "regard run --json, and run.json"});
  rows.push_back({"bake", "--help", "", "not a setting"});

  // track-markers: head_poses: {from: markers, ...}
  const std::string hp = "participants[].head_poses";
  rows.push_back({"track-markers", "--scene", "scene.file", "other.glb", false});
  rows.push_back({"track-markers", "--resource-folder", "scene.resources", "res", false});
  rows.push_back({"track-markers", "--markers", hp, "{from: markers, markers: map.yaml}"});
  rows.push_back({"track-markers", "--intrinsics", hp, "{from: markers, intrinsics: cal.json}"});
  rows.push_back({"track-markers", "--family", hp, "{from: markers, family: aruco4x4_50}"});
  rows.push_back({"track-markers", "--max-rms-px", hp, "{from: markers, max_rms_px: 1}"});
  rows.push_back({"track-markers", "--no-smooth", hp, "{from: markers, smooth: false}"});
  rows.push_back({"track-markers", "--acceleration", hp, "{from: markers, acceleration_m_s2: 3}"});
  rows.push_back({"track-markers", "--angular-acceleration", hp, "{from: markers, angular_acceleration_deg_s2: 300}"});
  rows.push_back({"track-markers", "--threads", "", "regard run --jobs shares the cores"});
  rows.push_back({"track-markers", "--overlay", "", "a video for checking by eye, not a result: regard track-markers"});
  rows.push_back({"track-markers", "--out", "", "the run writes participants/<id>/head_poses.csv and tracking.csv"});
  rows.push_back({"track-markers", "--json", "", "regard run --json, and run.json"});
  rows.push_back({"track-markers", "--help", "", "not a setting"});
  return rows;
}

// The long options a command's --help lists.
std::set<std::string> Options(const std::string& command) {
  const std::string cmd = std::string(REGARD_CLI) + " " + command + " --help 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string help;
  std::array<char, 4096> buf;
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) help.append(buf.data(), n);
  pclose(p);
  std::set<std::string> out;
  const std::regex option(R"((^|[\s,])(--[a-z][a-z0-9-]*))");
  for (std::sregex_iterator it(help.begin(), help.end(), option), end; it != end; ++it) out.insert((*it)[2]);
  return out;
}

// `root` with `value` at the dotted `key` (participants[] is the first participant).
void Set(YAML::Node node, const std::vector<std::string>& parts, std::size_t i, const YAML::Node& value) {
  if (i + 1 == parts.size()) {
    node[parts[i]] = value;
    return;
  }
  if (parts[i] == "participants[]") return Set(node["participants"][0], parts, i + 1, value);
  Set(node[parts[i]], parts, i + 1, value);
}
std::vector<std::string> Split(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream in(key);
  for (std::string part; std::getline(in, part, '.');) parts.push_back(part);
  return parts;
}

constexpr char kBase[] = R"(scene: {file: shelf.glb}
participants:
  - {id: p01, recording: p01.tsv}
)";

// Every stage setting of the study's participant, as one text.
std::string Fingerprint(const regard::studies::Study& s) {
  const regard::studies::StageSettings st = regard::studies::SettingsOf(s, 0);
  std::string f = st.markers + "|" + st.events + "|" + st.gaze + "|" + st.bake + "|" + st.summary;
  for (const auto& files : {st.markers_files, st.events_files, st.gaze_files})
    for (const std::string& x : files) f += "|" + x;
  return f;
}

regard::Result<regard::studies::Study> With(const fs::path& dir, const std::string& key, const std::string& value) {
  YAML::Node root = YAML::Load(kBase);
  Set(root, Split(key), 0, YAML::Load(value));
  YAML::Emitter e;
  e << root;
  return regard::studies::ParseStudy(e.c_str(), (dir / "study.yaml").string());
}

TEST(StudyOptions, EveryOptionOfTheCommandsHasAStudyKey) {
  const std::vector<Row> table = Table();
  for (const std::string command : {"events", "gaze", "calibrate", "bake", "track-markers"}) {
    const std::set<std::string> options = Options(command);
    ASSERT_GT(options.size(), 5u) << command;
    for (const std::string& o : options) {
      const bool listed = std::any_of(table.begin(), table.end(),
                                      [&](const Row& r) { return r.command == command && r.option == o; });
      EXPECT_TRUE(listed) << "regard " << command << " " << o
                          << " has no study-file key in this table (add the key to the study file, or say why a "
                             "run needs none)";
    }
    for (const Row& r : table) {
      if (r.command == command) {
        EXPECT_TRUE(options.count(r.option)) << "regard " << command << " has no " << r.option;
      }
    }
  }
}

TEST(StudyOptions, EveryKeyIsReadReachesTheCacheKeysAndIsDocumented) {
  const fs::path dir = regard::testing::TempDir();
  for (const char* f : {"shelf.glb", "other.glb", "p01.tsv", "map.yaml", "poses.csv", "cal.json", "targets.csv",
                        "reg.json"})
    regard::testing::WriteFile(dir / f, "x");
  fs::create_directories(dir / "res");
  auto base = regard::studies::ParseStudy(kBase, (dir / "study.yaml").string());
  ASSERT_TRUE(base.ok()) << base.status().ToString();
  const std::string before = Fingerprint(*base);
  std::ifstream in(regard::testing::SourceDir() / "docs" / "study-file.md");
  std::vector<std::string> doc_rows;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("| `", 0) == 0) doc_rows.push_back(line);
  ASSERT_GT(doc_rows.size(), 10u);
  std::set<std::string> seen;
  for (const Row& r : Table()) {
    if (r.key.empty() || !seen.insert(r.key + "=" + r.value).second) continue;
    SCOPED_TRACE(r.key + ": " + r.value);
    auto s = With(dir, r.key, r.value);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    if (r.changes) {
      EXPECT_NE(Fingerprint(*s), before) << "the key is read but reaches no stage's settings";
    }
    // A participant's key is also every participant's default.
    if (r.key.rfind("participants[].", 0) == 0) {
      auto d = With(dir, "defaults." + r.key.substr(15), r.value);
      ASSERT_TRUE(d.ok()) << d.status().ToString();
      EXPECT_EQ(Fingerprint(*d), Fingerprint(*s));
    }
    // Documented: named in a row's first cell, or its leaf in its parent's row (pipeline.fixations: `eyes`).
    const std::size_t dot = r.key.rfind('.');
    const std::string parent = r.key.substr(0, dot), leaf = r.key.substr(dot + 1);
    const bool documented = std::any_of(doc_rows.begin(), doc_rows.end(), [&](const std::string& row) {
      const std::string first = row.substr(0, row.find(" | "));  // the row's keys
      return first.find("`" + r.key + "`") != std::string::npos ||
             (first == "| `" + parent + "`" && row.find("`" + leaf + "`") != std::string::npos);
    });
    EXPECT_TRUE(documented) << "docs/study-file.md has no row for " << r.key;
  }
}

}  // namespace

namespace {

// The complete example of docs/study-file.md is a study file that reads (with its files there).
TEST(StudyOptions, TheDocumentedExampleReads) {
  std::ifstream in(regard::testing::SourceDir() / "docs" / "study-file.md");
  std::stringstream all;
  all << in.rdbuf();
  const std::string doc = all.str();
  const std::size_t from = doc.find("```yaml\n");
  ASSERT_NE(from, std::string::npos);
  const std::string yaml = doc.substr(from + 8, doc.find("```", from + 8) - from - 8);
  const fs::path dir = regard::testing::TempDir();
  for (const char* f : {"shelf.glb", "expert-01/gazedata.gz", "expert-01/head_poses.csv",
                        "expert-01/calibration_targets.csv", "novice-01/calibration.json"}) {
    fs::create_directories((dir / f).parent_path());
    regard::testing::WriteFile(dir / f, "x");
  }
  regard::testing::WriteFile(dir / "trials.csv",
                             "participant,trial,condition,start_s,end_s\nexpert-01,1,a,12,20\nnovice-01,1,b,0,9\n");
  auto s = regard::studies::ParseStudy(yaml, (dir / "study.yaml").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->participants.size(), 2u);
  EXPECT_EQ(s->participants[1].trials.rows.at(0).condition, "b");
  EXPECT_EQ(s->participants[1].reading.on_malformed, regard::ingest::MalformedRowPolicy::kSkip);
  EXPECT_EQ(regard::studies::PipelineOf(*s, s->participants[1]).gaze.eye, regard::gaze::RayEye::kLeft);
  EXPECT_EQ(regard::studies::PipelineOf(*s, s->participants[0]).gaze.eye, regard::gaze::RayEye::kCyclopean);
  EXPECT_EQ(s->subgroups.size(), 4u);  // all, experts, novices, young
}

}  // namespace
