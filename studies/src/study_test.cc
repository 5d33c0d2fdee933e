#include "regard/studies/study.h"

#include <gtest/gtest.h>

#include <sstream>

#include "regard/testing/support.h"

namespace regard::studies {
namespace {

namespace fs = std::filesystem;

// A study folder with a scene file and three recordings (their content does not matter here).
fs::path StudyDir() {
  const fs::path dir = regard::testing::TempDir();
  regard::testing::WriteFile(dir / "shelf.glb", "glTF");
  for (const char* p : {"p01", "p02", "p03"}) {
    fs::create_directories(dir / p);
    regard::testing::WriteFile(dir / p / "gazedata.gz", "x");
    regard::testing::WriteFile(dir / p / "head.csv", "time_s,node,px,py,pz,qx,qy,qz,qw\n");
  }
  return dir;
}

// Each line of `message` starts with the line of `want` at its place, and there are as many.
void ExpectLinesStartWith(const std::string& message, const std::vector<std::string>& want) {
  std::vector<std::string> lines;
  std::stringstream in(message);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), want.size()) << message;
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(lines[i].substr(0, want[i].size()), want[i]) << i;
}

constexpr char kGood[] = R"(study: shelf-test
scene:
  file: shelf.glb
  targets: ["product_*", shelf]
participants:
  - id: p01
    attributes: {group: expert, age: 34}
    recording: p01/gazedata.gz
    format: tobii-g3
    head_poses: p01/head.csv
  - id: p02
    attributes: {group: novice, age: 22}
    recording: p02/gazedata.gz
    head_poses: p02/head.csv
  - id: p03
    attributes: {group: novice, age: 41}
    recording: p03/gazedata.gz
    head_fixed: true
pipeline:
  fixations: {preset: tobii-glasses, options: {threshold_deg_s: 80}}
  gaze: {method: hybrid}
  attention: {theta_deg: 1.5}
  textures: {resolution: 128}
  baker: {visibility: shadowmap}
  colors: {colormap: inferno, scale: percentile, percentile: 95}
subgroups:
  experts: group == "expert"
  novices: group == "novice"
  young: age < 30
comparisons:
  - [experts, novices]
statistics: {permutations: 200, seed: 7}
outputs: {dir: results, renders: true, render_width: 640, render_height: 400, render_targets: 5, render_colors: original}
)";

TEST(Study, ReadsACompleteFile) {
  const fs::path dir = StudyDir();
  auto s = ParseStudy(kGood, (dir / "study.yaml").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->name, "shelf-test");
  EXPECT_EQ(s->scene, (dir / "shelf.glb").string());
  EXPECT_EQ(s->targets, (std::vector<std::string>{"product_*", "shelf"}));
  ASSERT_EQ(s->participants.size(), 3u);
  const Participant& p1 = s->participants[0];
  EXPECT_EQ(p1.id, "p01");
  EXPECT_EQ(p1.line, 6);
  EXPECT_EQ(p1.recording, (dir / "p01" / "gazedata.gz").string());
  EXPECT_EQ(p1.reading.format, "tobii-g3");
  EXPECT_EQ(p1.head_poses, (dir / "p01" / "head.csv").string());
  EXPECT_EQ(p1.attributes.at("group").text, "expert");
  EXPECT_EQ(*p1.attributes.at("age").number, 34.0);
  EXPECT_FALSE(p1.attributes.at("group").number.has_value());
  EXPECT_TRUE(s->participants[2].head_fixed);
  // Subgroups: "all" first, then the file's, each with its members.
  ASSERT_EQ(s->subgroups.size(), 4u);
  EXPECT_EQ(s->subgroups[0].name, "all");
  EXPECT_EQ(s->subgroups[0].members, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(s->subgroups[1].members, (std::vector<std::size_t>{0}));
  EXPECT_EQ(s->subgroups[2].members, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(s->subgroups[3].members, (std::vector<std::size_t>{1}));
  ASSERT_EQ(s->comparisons.size(), 1u);
  EXPECT_EQ(s->comparisons[0].a, 1u);
  EXPECT_EQ(s->comparisons[0].b, 2u);
  // The pipeline: the preset with its override, and the baker's settings.
  const Pipeline& p = s->pipeline;
  EXPECT_EQ(p.detector.method, "ivt");
  EXPECT_EQ(p.detector.ivt.threshold_deg_s, 80.0);
  EXPECT_EQ(p.gaze.method, gaze::PorMethod::kHybrid);
  EXPECT_EQ(p.bake.model.theta_deg, 1.5);
  EXPECT_EQ(p.bake.resolution, 128);
  EXPECT_EQ(p.bake.visibility, heatmap::Visibility::kShadowMap);
  EXPECT_EQ(p.color.colormap, "inferno");
  EXPECT_EQ(p.color.scale, heatmap::Scale::kPercentile);
  EXPECT_EQ(p.color.percentile, 95.0);
  EXPECT_EQ(s->permutations, 200);
  EXPECT_EQ(s->seed, 7u);
  EXPECT_EQ(s->out, (dir / "results").string());
  EXPECT_TRUE(s->renders);
  EXPECT_EQ(s->render_width, 640);
  EXPECT_EQ(s->render_scene_colors, heatmap::SceneColors::kOriginal);
  EXPECT_EQ(s->render_height, 400);
  EXPECT_EQ(s->render_targets, 5);
}

TEST(Study, RenderSettingsOutOfRangeAreNamed) {
  const fs::path dir = StudyDir();
  auto s = ParseStudy(
      "scene: {file: shelf.glb}\nparticipants:\n  - {id: a, recording: p01/gazedata.gz}\n"
      "outputs: {renders: maybe, render_width: 8, render_targets: -1, render_size: 3, render_colors: "
      "sepia}\n",
      (dir / "r.yaml").string());
  ASSERT_FALSE(s.ok());
  const std::string& m = s.status().message();
  EXPECT_NE(m.find("r.yaml:4:20: outputs.renders: expected true or false, got 'maybe'"), std::string::npos)
      << m;
  EXPECT_NE(m.find("outputs.render_width: must be 16 to 8192 pixels"), std::string::npos) << m;
  EXPECT_NE(m.find("outputs.render_targets: must be in [0, 100]"), std::string::npos) << m;
  EXPECT_NE(m.find("outputs.render_colors: expected one of grey, original, got 'sepia'"), std::string::npos)
      << m;
  EXPECT_NE(m.find("outputs.render_size: unknown key (expected one of: dir, renders, render_width, "
                   "render_height, render_targets, render_colors, trial_textures)"),
            std::string::npos)
      << m;
}

TEST(Study, DefaultsAreThoseOfAStudy) {
  const fs::path dir = StudyDir();
  auto s = ParseStudy("scene: {file: shelf.glb}\nparticipants:\n  - {id: a, recording: p01/gazedata.gz}\n",
                      (dir / "minimal.yaml").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->name, "minimal");
  EXPECT_EQ(s->out, (dir / "minimal-results").string());
  EXPECT_EQ(s->pipeline.detector.preset, "tobii-glasses");
  EXPECT_EQ(s->pipeline.bake.resolution, 0);  // automatic
  EXPECT_EQ(s->pipeline.bake.visibility, heatmap::Visibility::kExact);
  EXPECT_EQ(s->pipeline.gaze.method, gaze::PorMethod::kRaycast);
  ASSERT_EQ(s->subgroups.size(), 1u);
  EXPECT_EQ(s->subgroups[0].name, "all");
  EXPECT_EQ(s->permutations, 1000);
}

// Every mistake of the file at once, each with its line, column and key.
TEST(Study, ReportsEveryErrorOfTheFileAtOnce) {
  const fs::path dir = StudyDir();
  const std::string path = (dir / "bad.yaml").string();
  const std::string text = R"(scene:
  fille: shelf.glb
participants:
  - id: p01
    attributes: {group: expert, age: 34}
    recording: p01/gazedata.gz
    format: tobi-g3
  - id: p01
    recording: p09/gazedata.gz
    head_fixed: maybe
pipeline:
  baker: {visibility: shadow}
  attention: {theta_deg: fast}
  fixations: {preset: tobii-glasses, options: {treshold_deg_s: 80}}
subgroups:
  experts: grup == "expert"
  novices: group == novice
comparisons:
  - [experts, beginners]
)";
  auto s = ParseStudy(text, path);
  ASSERT_FALSE(s.ok());
  const std::vector<std::string> want = {
      path +
          ":2:3: scene.fille: unknown key (expected one of: file, targets, resources, registration, "
          "loop_animations, share_instances); did you mean "
          "'file'?",
      path + ":2:3: scene.file: missing (required)",
      path + ":7:13: participants[0].format: unknown format 'tobi-g3' (expected one of: ",
      path + ":8:9: participants[1].id: 'p01' is used twice (first at line 4, letter case aside)",
      path + ":9:16: participants[1].recording: no such file or folder: " +
          (dir / "p09" / "gazedata.gz").string(),
      path + ":10:17: participants[1].head_fixed: expected true or false, got 'maybe'",
      path +
          ":12:23: pipeline.baker.visibility: expected one of exact, shadowmap, none, got 'shadow'; did you "
          "mean "
          "'shadowmap'?",
      path + ":13:26: pipeline.attention.theta_deg: expected a number, got 'fast'",
      path + ":14:14: pipeline.fixations: options.treshold_deg_s: unknown option for ivt (expected one of: ",
      path +
          ":16:12: subgroups.experts: no participant has the attribute 'grup' (they have: age, group, id); "
          "did you "
          "mean 'group'?",
      path +
          ":17:12: subgroups.novices: 'group == novice': column 10: expected a value (a quoted text or a "
          "number) "
          "after the comparison, got 'novice' (quote text: \"novice\")",
      path + ":19:15: comparisons[0]: no subgroup named 'beginners' (subgroups: all)",
  };
  ExpectLinesStartWith(s.status().message(), want);
}

// scene.resources: folders (one or a list) where the scene's external buffers and images may also
// lie, relative to the study file; each must exist.
TEST(Study, SceneResourcesAreFoldersThatExist) {
  const fs::path dir = StudyDir();
  fs::create_directories(dir / "assets" / "textures");
  const std::string path = (dir / "study.yaml").string();
  const std::string participants =
      "participants:\n  - {id: p01, recording: p01/gazedata.gz, head_fixed: true}\n";
  auto one = ParseStudy("scene: {file: shelf.glb, resources: assets}\n" + participants, path);
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  ASSERT_EQ(one->scene_resources.size(), 1u);
  EXPECT_EQ(fs::path(one->scene_resources[0]), dir / "assets");
  auto two =
      ParseStudy("scene: {file: shelf.glb, resources: [assets, assets/textures]}\n" + participants, path);
  ASSERT_TRUE(two.ok()) << two.status().ToString();
  EXPECT_EQ(two->scene_resources.size(), 2u);
  auto bad =
      ParseStudy("scene:\n  file: shelf.glb\n  resources: [assets, asets, {a: 1}]\n" + participants, path);
  ASSERT_FALSE(bad.ok());
  ExpectLinesStartWith(bad.status().message(),
                       {path + ":3:23: scene.resources: no such folder: " + (dir / "asets").string(),
                        path + ":3:30: scene.resources: expected a folder, or a list of folders, got a map"});
}

// Ids name folders of the results: '..' would write a participant's outputs into the results'
// root, '' names no folder, and 300 characters pass no file system.
TEST(Study, IdsAreValidFileNamesOnEveryFileSystem) {
  const fs::path dir = StudyDir();
  const std::string path = (dir / "ids.yaml").string();
  const std::string text = R"(scene: {file: shelf.glb}
participants:
  - {id: "..", recording: p01/gazedata.gz}
  - {id: ".", recording: p01/gazedata.gz}
  - {id: "", recording: p01/gazedata.gz}
  - {id: )" + std::string(300, 'a') +
                           R"(, recording: p01/gazedata.gz}
  - {id: CON, recording: p01/gazedata.gz}
  - {id: P02, recording: p02/gazedata.gz}
  - {id: p02, recording: p02/gazedata.gz}
  - {id: "a/b", recording: p03/gazedata.gz}
subgroups:
  "..": "true"
  aux.txt: "true"
)";
  auto s = ParseStudy(text, path);
  ASSERT_FALSE(s.ok());
  const std::vector<std::string> want = {
      path + ":3:10: participants[0].id: '..' may not start with '.'",
      path + ":4:10: participants[1].id: '.' may not start with '.'",
      path + ":5:10: participants[2].id: '' is empty",
      path + ":6:10: participants[3].id: '" + std::string(40, 'a') +
          "… (300 characters)' has 300 characters; at most 64",
      path + ":7:10: participants[4].id: 'CON' is a reserved file name on Windows",
      path + ":9:10: participants[6].id: 'p02' is used twice (first at line 8, letter case aside)",
      path + ":10:10: participants[7].id: 'a/b' use letters, digits, '-', '_' and '.' only",
      path + ":12:3: subgroups...: the name may not start with '.'",
      path + ":13:3: subgroups.aux.txt: the name is a reserved file name on Windows",
  };
  ExpectLinesStartWith(s.status().message(), want);
}

TEST(Study, CalibrationTargetsAndTheAnalysedPart) {
  const fs::path dir = StudyDir();
  regard::testing::WriteFile(dir / "p01" / "targets.csv", "name,x,y,z,start_s,end_s,held_out\n");
  regard::testing::WriteFile(dir / "p01" / "cal.json", "{}");
  auto s = ParseStudy(
      "scene: {file: shelf.glb}\nparticipants:\n"
      "  - {id: a, recording: p01/gazedata.gz, calibration_targets: p01/targets.csv,"
      " analysis_start_s: 12.5, analysis_end_s: 60}\n",
      (dir / "cal.yaml").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->participants[0].calibration_targets, (dir / "p01" / "targets.csv").string());
  EXPECT_EQ(s->participants[0].analysis_start_s, 12.5);
  EXPECT_EQ(s->participants[0].analysis_end_s, 60.0);
  auto both = ParseStudy(
      "scene: {file: shelf.glb}\nparticipants:\n"
      "  - {id: a, recording: p01/gazedata.gz, calibration: p01/cal.json,\n"
      "     calibration_targets: p01/targets.csv, analysis_start_s: 30, analysis_end_s: 20}\n",
      (dir / "both.yaml").string());
  ASSERT_FALSE(both.ok());
  EXPECT_NE(
      both.status().message().find("both.yaml:4:27: participants[0].calibration_targets: give calibration (a "
                                   "fitted file) or calibration_targets (fit it here), not both"),
      std::string::npos)
      << both.status().message();
  EXPECT_NE(both.status().message().find("participants[0].analysis_end_s: must be after analysis_start_s"),
            std::string::npos)
      << both.status().message();
}

// defaults: what every participant has unless it gives its own; a participant's pipeline overrides
// the study's fixations, gaze and calibration, never what is summed across participants.
TEST(Study, DefaultsAndEachParticipantsOwnSettings) {
  const fs::path dir = StudyDir();
  regard::testing::WriteFile(dir / "map.yaml", "time: {column: t}\n");
  regard::testing::WriteFile(dir / "p02" / "objects.csv", "time_s,node,px,py,pz,qx,qy,qz,qw\n");
  auto s = ParseStudy(R"(scene: {file: shelf.glb, share_instances: true}
defaults:
  attributes: {site: lab-a}
  format: delimited
  mapping: map.yaml
  screen: {width_m: 0.53, height_m: 0.3, width_px: 1920, height_px: 1080, distance_m: 0.65}
  on_malformed: skip
  duplicates: repair
  head_pose_offset_ms: 12.5
  analysis_start_s: 10
participants:
  - id: a
    recording: p01/gazedata.gz
  - id: b
    attributes: {site: lab-b, age: 30}
    recording: p02/gazedata.gz
    on_malformed: error
    min_confidence: 0.8
    clock_jumps: error
    head_pose_drift_ppm: -40
    pupil_marker_size_m: 0.05
    object_poses: p02/objects.csv
    analysis_start_s: 0
    pipeline:
      fixations: {preset: pupil-3d, eyes: left, vendor_blinks: false}
      gaze: {eye: right}
      calibration: {fit_depth: true, position_prior_mm: 2}
pipeline:
  fixations: {frame: head, options: {threshold_deg_s: 80}}
  gaze: {cone_deg: 2}
  calibration: {targets_frame: head, skip_ms: 150}
  baker: {max_memory_gb: 4}
)",
                      (dir / "defaults.yaml").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->share_instances);
  EXPECT_EQ(s->pipeline.bake.max_memory_bytes, 4'000'000'000u);
  const Participant& a = s->participants[0];
  const Participant& b = s->participants[1];
  EXPECT_EQ(a.attributes.at("site").text, "lab-a");
  EXPECT_EQ(b.attributes.at("site").text, "lab-b");
  for (const Participant* p : {&a, &b}) {
    EXPECT_EQ(p->reading.format, "delimited");
    EXPECT_EQ(p->reading.mapping_file, dir / "map.yaml");
    ASSERT_TRUE(p->reading.screen.has_value());
    EXPECT_EQ(p->reading.screen->width_px, 1920);
    EXPECT_EQ(p->reading.screen->distance_m, 0.65);
    EXPECT_EQ(p->reading.timestamps.duplicates, ingest::AnomalyPolicy::kRepair);
    EXPECT_EQ(p->head_pose_options.offset_ms, 12.5);
  }
  EXPECT_EQ(a.reading.on_malformed, ingest::MalformedRowPolicy::kSkip);
  EXPECT_EQ(b.reading.on_malformed, ingest::MalformedRowPolicy::kError);
  EXPECT_EQ(a.reading.min_confidence, 0.6);
  EXPECT_EQ(b.reading.min_confidence, 0.8);
  EXPECT_EQ(a.reading.timestamps.clock_jumps, ingest::AnomalyPolicy::kWarn);
  EXPECT_EQ(b.reading.timestamps.clock_jumps, ingest::AnomalyPolicy::kError);
  EXPECT_EQ(b.head_pose_options.drift_ppm, -40);
  EXPECT_EQ(b.head_pose_options.pupil_marker_size_m, 0.05);
  EXPECT_EQ(b.object_poses, (dir / "p02" / "objects.csv").string());
  EXPECT_EQ(a.analysis_start_s, 10);
  EXPECT_EQ(b.analysis_start_s, 0);
  // The study's pipeline, and b's own over it (a's is the study's itself: a change to it after
  // reading reaches a).
  EXPECT_EQ(&PipelineOf(*s, a), &s->pipeline);
  ASSERT_TRUE(b.pipeline.has_value());
  EXPECT_EQ(PipelineOf(*s, a).detector.preset, "tobii-glasses");
  EXPECT_EQ(PipelineOf(*s, a).detector.angles.frame, GazeFrame::kHead);
  EXPECT_EQ(PipelineOf(*s, a).detector.angles.eyes, fixations::EyeChoice::kMean);
  EXPECT_TRUE(PipelineOf(*s, a).detector.angles.vendor_blinks);
  EXPECT_EQ(PipelineOf(*s, a).detector.ivt.threshold_deg_s, 80);
  EXPECT_EQ(PipelineOf(*s, b).detector.preset, "pupil-3d");
  EXPECT_EQ(PipelineOf(*s, b).detector.angles.frame, GazeFrame::kHead);  // the study's, kept
  EXPECT_EQ(PipelineOf(*s, b).detector.angles.eyes, fixations::EyeChoice::kLeft);
  EXPECT_FALSE(PipelineOf(*s, b).detector.angles.vendor_blinks);
  EXPECT_EQ(PipelineOf(*s, a).gaze.eye, gaze::RayEye::kCyclopean);
  EXPECT_EQ(PipelineOf(*s, b).gaze.eye, gaze::RayEye::kRight);
  EXPECT_TRUE(PipelineOf(*s, b).gaze.use_cone);  // the study's cone, kept
  EXPECT_EQ(PipelineOf(*s, b).gaze.cone.tolerance_deg, 2);
  EXPECT_EQ(PipelineOf(*s, a).calibration.targets_frame, gaze::TargetsFrame::kHead);
  EXPECT_EQ(PipelineOf(*s, a).calibration.skip_ms, 150);
  EXPECT_FALSE(PipelineOf(*s, a).calibration.fit_depth);
  EXPECT_TRUE(PipelineOf(*s, b).calibration.fit_depth);
  EXPECT_DOUBLE_EQ(PipelineOf(*s, b).calibration.position_prior_m, 0.002);
  EXPECT_EQ(PipelineOf(*s, b).calibration.skip_ms, 150);
  // Every one of them reaches the stages' settings (the cache keys): a and b differ in each stage
  // the overrides touch.
  const StageSettings sa = SettingsOf(*s, 0), sb = SettingsOf(*s, 1);
  EXPECT_NE(sa.events, sb.events);
  EXPECT_NE(sa.gaze, sb.gaze);
  EXPECT_EQ(sa.bake, sb.bake);
  EXPECT_EQ(sb.gaze_files,
            std::vector<std::string>{"object_poses=" + (dir / "p02" / "objects.csv").string()});
  EXPECT_EQ(sa.events_files, std::vector<std::string>{"mapping=" + (dir / "map.yaml").string()});
}

TEST(Study, BadDefaultsAndOverridesAreNamed) {
  const fs::path dir = StudyDir();
  auto s = ParseStudy(R"(scene: {file: shelf.glb}
defaults:
  on_malformed: skp
  screen: {width_m: 0.5, height_m: 0.3, width_px: 1920}
  id: x
  head_fixed: true
participants:
  - id: a
    recording: p01/gazedata.gz
    head_poses: p01/head.csv
    pipeline:
      attention: {theta_deg: 2}
      gaze: {eye: centre}
      fixatons: {}
  - id: b
    recording: p02/gazedata.gz
    pipeline: {fixations: {frame: screen, options: {treshold_deg_s: 80}}}
)",
                      (dir / "bad.yaml").string());
  ASSERT_FALSE(s.ok());
  const std::string path = (dir / "bad.yaml").string();
  ExpectLinesStartWith(
      s.status().message(),
      {path + ":3:17: defaults.on_malformed: expected one of error, skip, got 'skp'; did you mean 'skip'?",
       path + ":4:11: defaults.screen.height_px: missing (a screen needs width_m, height_m, width_px, "
              "height_px, "
              "distance_m)",
       path + ":4:11: defaults.screen.distance_m: missing",
       path + ":4:11: defaults.screen: every size and the distance must be > 0",
       path + ":5:3: defaults.id: unknown key (expected one of: attributes, format, ",
       path + ":6:15: defaults.head_fixed: give head_poses or head_fixed, not both",
       path +
           ":12:7: participants[0].pipeline.attention: is the study's, the same for every participant (their "
           "textures are summed and compared on one scale): set it in pipeline.attention",
       path +
           ":13:19: participants[0].pipeline.gaze.eye: expected one of cyclopean, left, right, got 'centre'",
       path + ":14:7: participants[0].pipeline.fixatons: unknown key (expected one of: fixations, gaze, "
              "calibration); did you mean 'fixations'?",
       path + ":17:27: participants[1].pipeline.fixations: options.treshold_deg_s: unknown option for ivt",
       path + ":17:35: participants[1].pipeline.fixations.frame: expected one of auto, head, world, got "
              "'screen'"});
}

// head_poses: {from: markers}: the scene video (the recording by default), its intrinsics and the
// marker map, given once in defaults; what is wrong is named with its line.
TEST(Study, HeadPosesFromMarkersAreReadAndTheirMistakesNamed) {
  const fs::path dir = StudyDir();
  regard::testing::WriteFile(dir / "camera.yaml", "width: 1280\n");
  regard::testing::WriteFile(dir / "markers.yaml", "markers: []\n");
  regard::testing::WriteFile(dir / "p02" / "world.mp4", "x");
  auto s = ParseStudy(R"(scene: {file: shelf.glb}
defaults:
  head_poses: {from: markers, intrinsics: camera.yaml, family: aruco4x4_50}
participants:
  - {id: a, recording: p01/gazedata.gz}
  - id: b
    recording: p02/gazedata.gz
    head_poses: {from: markers, video: p02/world.mp4, markers: markers.yaml, smooth: false, max_rms_px: 1.5}
  - {id: c, recording: p03/gazedata.gz, head_poses: p03/head.csv}
)",
                      (dir / "study.yaml").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const Participant& a = s->participants[0];
  ASSERT_TRUE(a.head_from_markers.has_value());
  EXPECT_EQ(a.head_from_markers->intrinsics, (dir / "camera.yaml").string());
  EXPECT_EQ(a.head_from_markers->video, "");  // the recording itself
  EXPECT_EQ(a.head_from_markers->options.family, "aruco4x4_50");
  EXPECT_TRUE(a.head_from_markers->options.smooth.enabled);
  const Participant& b = s->participants[1];
  ASSERT_TRUE(b.head_from_markers.has_value());
  EXPECT_EQ(b.head_from_markers->video, (dir / "p02" / "world.mp4").string());
  EXPECT_EQ(b.head_from_markers->markers, (dir / "markers.yaml").string());
  EXPECT_EQ(b.head_from_markers->intrinsics, (dir / "camera.yaml").string());  // from defaults
  EXPECT_FALSE(b.head_from_markers->options.smooth.enabled);
  EXPECT_EQ(b.head_from_markers->options.pose.max_rms_px, 1.5);
  EXPECT_FALSE(s->participants[2].head_from_markers.has_value());
  EXPECT_EQ(s->participants[2].head_poses, (dir / "p03" / "head.csv").string());
  // Each setting reaches the tracking stage's key; the events stage takes the tracked file at run time.
  EXPECT_NE(SettingsOf(*s, 1).markers.find("smooth=0"), std::string::npos);
  EXPECT_NE(SettingsOf(*s, 0).markers, SettingsOf(*s, 1).markers);
  EXPECT_EQ(SettingsOf(*s, 2).markers, "");
  auto bad = ParseStudy(R"(scene: {file: shelf.glb}
participants:
  - id: a
    recording: p01/gazedata.gz
    head_poses: {from: mocap, intrinsics: camera.yaml}
  - id: b
    recording: p02/gazedata.gz
    head_poses: {from: markers, familly: apriltag36h11}
  - id: c
    recording: p03/gazedata.gz
    head_fixed: true
    head_poses: {from: markers, intrinsics: camera.yaml, family: qr}
)",
                        (dir / "bad.yaml").string());
  ASSERT_FALSE(bad.ok());
  const std::string path = (dir / "bad.yaml").string();
  ExpectLinesStartWith(bad.status().message(),
                       {path + ":5:24: participants[0].head_poses.from: expected markers, got 'mocap'",
                        path + ":8:33: participants[1].head_poses.familly: unknown key",
                        path + ":11:17: participants[2].head_fixed: give head_poses or head_fixed, not both",
                        path + ":12:66: participants[2].head_poses.family: unknown family 'qr'"});
}

// participants[].trials: one source, each checked before anything runs.
TEST(Study, TrialsComeFromOneSourceAndBadOnesAreNamed) {
  const fs::path dir = StudyDir();
  regard::testing::WriteFile(dir / "trials.csv",
                             "trial,participant,start_s,end_s,note\nt1,a,0,5,x\nt2,a,5,9,y\n");
  auto s = ParseStudy(R"(scene: {file: shelf.glb}
defaults:
  trials: {markers: {start: '^TRIALID (\S+)', end: '^TRIAL_RESULT', condition: 'cond=(\w+)', kind: message}}
participants:
  - {id: a, recording: p01/gazedata.gz, trials: {table: trials.csv, clock: recording}}
  - {id: b, recording: p02/gazedata.gz}
  - {id: c, recording: p03/gazedata.gz, trials: {labels: trial}}
  - {id: d, recording: p03/gazedata.gz, trials: {window_s: 30}}
)",
                      (dir / "trials.yaml").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const TrialSource& a = s->participants[0].trials;
  EXPECT_EQ(a.kind, TrialSource::Kind::kTable);
  EXPECT_TRUE(a.recording_clock);
  ASSERT_EQ(a.rows.size(), 2u);
  EXPECT_EQ(a.rows[1].trial, "t2");
  EXPECT_EQ(a.rows[1].end_s, 9);
  EXPECT_EQ(a.rows[1].line, 3);
  EXPECT_EQ(s->participants[1].trials.kind, TrialSource::Kind::kMarkers);
  EXPECT_EQ(s->participants[1].trials.markers.condition, "cond=(\\w+)");
  EXPECT_EQ(s->participants[2].trials.labels, "trial");
  EXPECT_EQ(s->participants[3].trials.window_s, 30);
  EXPECT_NE(SettingsOf(*s, 1).events, SettingsOf(*s, 2).events);
  EXPECT_EQ(SettingsOf(*s, 0).events_files,
            std::vector<std::string>{"trials=" + (dir / "trials.csv").string()});

  auto bad = ParseStudy(R"(scene: {file: shelf.glb}
participants:
  - {id: a, recording: p01/gazedata.gz, trials: {markers: {start: 'TRIALID ('}}}
  - {id: b, recording: p02/gazedata.gz, trials: {window_s: 0}}
  - {id: c, recording: p03/gazedata.gz, trials: {window_s: 5, labels: x}}
  - {id: d, recording: p03/gazedata.gz, trials: {labels: x, clock: recording}}
  - {id: e, recording: p03/gazedata.gz, trials: {tabel: t.csv}}
)",
                        (dir / "bad.yaml").string());
  ASSERT_FALSE(bad.ok());
  const std::string path = (dir / "bad.yaml").string();
  ExpectLinesStartWith(
      bad.status().message(),
      {path + ":3:67: participants[0].trials.markers.start: 'TRIALID (' is not a regular expression",
       path + ":4:60: participants[1].trials.window_s: must be > 0 seconds",
       path + ":5:49: participants[2].trials: give one of markers, table, labels or window_s (got 2)",
       path + ":6:68: participants[3].trials.clock: is for a trials table's times",
       path + ":7:49: participants[4].trials: give one of markers, table, labels or window_s (got 0)",
       path + ":7:50: participants[4].trials.tabel: unknown key (expected one of: markers, table, clock, "
              "labels, "
              "window_s); did you mean 'table'?"});
}

TEST(Study, NotYamlNamesTheLine) {
  auto s = ParseStudy("scene: {file: a.glb\nparticipants: [\n", "broken.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kParseError);
  EXPECT_EQ(s.status().message().rfind("broken.yaml:", 0), 0u) << s.status().message();
  EXPECT_NE(s.status().message().find("not valid YAML"), std::string::npos);
  auto list = ParseStudy("- a\n- b\n", "list.yaml");
  ASSERT_FALSE(list.ok());
  EXPECT_NE(list.status().message().find("expected a study"), std::string::npos);
  auto none = LoadStudy((regard::testing::TempDir() / "absent.yaml").string());
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
}

TEST(Study, MissingPartsAreNamed) {
  auto s = ParseStudy("study: x\n", "empty.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("empty.yaml:1:1: scene: missing (required)"), std::string::npos)
      << s.status().message();
  EXPECT_NE(s.status().message().find("participants: missing (required)"), std::string::npos);
}

}  // namespace
}  // namespace regard::studies
