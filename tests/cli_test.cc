// The regard command end to end: exit codes, messages and the JSON summary.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "regard/core/files.h"
#include "regard/heatmap/export.h"
#include "regard/heatmap/render.h"
#include "regard/scene/poses.h"
#include "regard/testing/support.h"
#include "regard/tracking/marker_map.h"
#include "regard/tracking/synth.h"

namespace {

struct CliRun {
  int code;
  std::string out;  // stdout and stderr
};

// `stderr_to`: where the command's stderr goes ("&1": with stdout, into `out`).
CliRun RegardOnce(const std::string& args, const std::string& stderr_to = "&1") {
  std::string cmd = std::string(REGARD_CLI) + " " + args + " 2>" + stderr_to;
  FILE* p = popen(cmd.c_str(), "r");
  CliRun r{-1, ""};
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// In the sanitizer build, LeakSanitizer's own stop-the-world tracer now and then crashes at a
// process's exit under load ("Tracer caught signal 11" then "LeakSanitizer has encountered a fatal
// error", google/sanitizers#1353) after the command did all its work. That is the checker failing,
// not a leak (a leak is reported as "detected memory leaks" and fails as before): run it again,
// twice at most. A command whose output depends on what an earlier try left (a study run's cache)
// passes `undo`, which puts back what the try found before each retry.
CliRun Regard(const std::string& args, const std::function<void()>& undo = {}) {
  CliRun r = RegardOnce(args);
  for (int retry = 0;
       retry < 2 && r.out.find("LeakSanitizer has encountered a fatal error") != std::string::npos; ++retry) {
    if (undo) undo();
    r = RegardOnce(args);
  }
  return r;
}

// stdout alone (a --json summary), the rest thrown away.
nlohmann::json RegardJson(const std::string& args) {
  const CliRun r = RegardOnce(args, "/dev/null");
  EXPECT_EQ(r.code, 0) << args << "\n" << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << "not JSON alone on stdout: " << r.out;
  return j;
}

TEST(Cli, VersionAndHelp) {
  CliRun v = Regard("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out, "regard 0.1.0\n");
  CliRun h = Regard("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("inspect"), std::string::npos);
  EXPECT_NE(h.out.find("simulate"), std::string::npos);
  // A command line regard cannot run exits 2 (as other tools do), saying what is wrong.
  const CliRun none = Regard("");
  EXPECT_EQ(none.code, 2);
  EXPECT_EQ(none.out, "regard: a command is required (regard --help lists them)\n");
  const CliRun typo = Regard("inspec x.tsv");
  EXPECT_EQ(typo.code, 2);
  EXPECT_EQ(typo.out,
            "regard: unknown command 'inspec'; did you mean 'inspect'? (regard --help lists them)\n");
  EXPECT_EQ(Regard("frobnicate").out, "regard: unknown command 'frobnicate' (regard --help lists them)\n");
  // An unknown option is named with the closest, even where CLI11 would first name a missing one.
  const CliRun flag = Regard("bake --scnee room.gltf --events e.tsv");
  EXPECT_EQ(flag.code, 2);
  EXPECT_EQ(
      flag.out,
      "regard bake: unknown option '--scnee'; did you mean '--scene'? (regard bake --help lists them)\n");
  const CliRun value = Regard("bake --scene a.glb --events e.tsv --resolution many");
  EXPECT_EQ(value.code, 2);
  EXPECT_NE(value.out.find("regard bake: Could not convert: --resolution = many"), std::string::npos)
      << value.out;
}

// The command's start loads only the libraries every command needs: OpenImageIO and OpenCV's
// videoio (with FFmpeg, ~230 libraries between them, ~0.2 s of every start) are in modules loaded
// by the commands that write images or read videos (regard/core/module.h).
TEST(Cli, AStartLoadsNoneOfTheHeavyLibraries) {
  const std::string cmd = "LD_TRACE_LOADED_OBJECTS=1 " + std::string(REGARD_CLI) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string libraries;
  std::array<char, 4096> buf;
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) libraries.append(buf.data(), n);
  ASSERT_EQ(pclose(p), 0) << libraries;
  EXPECT_NE(libraries.find("libopencv_core"), std::string::npos) << libraries;  // the list is the real one
  for (const char* heavy : {"libopencv_videoio", "libavcodec", "libgstreamer", "libOpenImageIO", "libgdal"})
    EXPECT_EQ(libraries.find(heavy), std::string::npos) << heavy << " loads with every start:\n" << libraries;
}

TEST(Cli, SimulateThenInspectJsonFindsThePlantedFigures) {
  auto dir = regard::testing::TempDir();
  const std::string file = (dir / "gazedata.gz").string();
  CliRun s = Regard("simulate " + file + " --duration 30 --rate 100 --noise 0.05 --seed 2");
  ASSERT_EQ(s.code, 0) << s.out;
  CliRun i = Regard("inspect " + file + " --json");
  ASSERT_EQ(i.code, 0) << i.out;
  auto j = nlohmann::json::parse(i.out);
  EXPECT_EQ(j["format"], "tobii-g3");
  EXPECT_EQ(j["samples"], 3000);
  EXPECT_NEAR(j["measured_rate_hz"].get<double>(), 100.0, 0.01);
  // 7 blinks of 150 ms in 30 s -> 105 samples without data.
  EXPECT_EQ(j["eyes"]["left"]["status"]["loss"], 105);
  EXPECT_NEAR(j["eyes"]["left"]["precision_std_deg"].get<double>(), 0.05 * std::sqrt(2.0), 0.01);
}

TEST(Cli, BadInputExitsOneWithTheMessage) {
  auto dir = regard::testing::TempDir();
  regard::testing::WriteFile(dir / "g.csv",
                             "gaze_timestamp,confidence,base_data\n1.0,0.9,1.0-0\nbad,0.9,1.0-0\n");
  CliRun r = Regard("inspect " + (dir / "g.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("g.csv:3: column 'gaze_timestamp': expected a number, got 'bad'"), std::string::npos)
      << r.out;
  CliRun missing = Regard("inspect /nonexistent.csv");
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.out.find("/nonexistent.csv"), std::string::npos);
  CliRun typo = Regard("inspect " + (dir / "g.csv").string() + " --on-malformed skp");
  EXPECT_NE(typo.code, 0);
  EXPECT_NE(typo.out.find("--on-malformed: skp not in {error,skip}"), std::string::npos) << typo.out;
  CliRun policy = Regard("inspect " + (dir / "g.csv").string() + " --on-malformed skip");
  EXPECT_EQ(policy.code, 0) << policy.out;
  EXPECT_NE(policy.out.find("skipped 1 malformed row(s)"), std::string::npos) << policy.out;
}

TEST(Cli, SamplesWritesEveryColumnAndNamesAFolderItCannotWriteIn) {
  auto dir = regard::testing::TempDir();
  const std::string file = (dir / "gazedata.gz").string();
  ASSERT_EQ(Regard("simulate " + file + " --duration 2 --rate 100 --seed 3").code, 0);
  const std::string table = (dir / "samples.tsv").string();
  CliRun r = Regard("samples " + file + " --out " + table);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("200 samples, 29 columns"), std::string::npos) << r.out;
  std::ifstream in(table);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header.substr(0, 41), "time_ns\tleft_status\tleft_origin_x\tleft_or");
  EXPECT_EQ(first.substr(0, 8), "0\tvalid\t");
  std::size_t rows = 1;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 200u);
  CliRun bad = Regard("samples " + file + " --out " + (dir / "no" / "such" / "folder.tsv").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("no/such/folder.tsv: cannot write"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "no"));
}

// The adaptive detector from the command line: its PSO class in events.tsv and the agreement, every
// option in the sidecar, and the events.tsv read back as a reference agreeing with itself.
TEST(Cli, AdaptiveEventsCarryOscillationsAndEveryOption) {
  REGARD_DATA_OR_SKIP(path, "andersson2017/img/TL20_img_konijntjes_labelled_MN.tsv");
  const std::string mapping =
      (regard::testing::SourceDir() / "bench/data/andersson2017.format.yaml").string();
  auto dir = regard::testing::TempDir();
  const std::string out = (dir / "a.tsv").string();
  CliRun e =
      Regard("events " + path.string() + " --mapping " + mapping + " --preset adaptive-static --out " + out);
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_NE(e.out.find("post-saccadic oscillations"), std::string::npos) << e.out;
  auto side = nlohmann::json::parse(regard::testing::ReadGunzip(dir / "a.json"));
  EXPECT_EQ(side["method"], "adaptive");
  EXPECT_EQ(side["preset"], "adaptive-static");
  EXPECT_EQ(side["options"]["noise_factor"], 6.0);
  EXPECT_EQ(side["options"]["pursuit_threshold_deg_s"], 0.0);
  EXPECT_EQ(side["options"]["blinks"]["loss_blink_min_ms"], 75.0);
  EXPECT_EQ(side["counts"]["pursuit"], 0);
  EXPECT_GT(side["counts"]["pso"].get<int>(), 5);  // 14 on this picture; the coder marks 18
  CliRun a = Regard("agreement " + path.string() + " --mapping " + mapping +
                    " --labels label --preset adaptive-static --json");
  ASSERT_EQ(a.code, 0) << a.out;
  auto j = nlohmann::json::parse(a.out);
  EXPECT_GT(j["classes"]["fixation"]["kappa"].get<double>(), 0.8);  // 0.88 (tobii-ivt: 0.6-0.7)
  EXPECT_GT(j["classes"]["pso"]["kappa"].get<double>(), 0.5);       // 0.63
  CliRun self = Regard("agreement " + path.string() + " --mapping " + mapping + " --events " + out +
                       " --preset adaptive-static --json");
  ASSERT_EQ(self.code, 0) << self.out;
  auto js = nlohmann::json::parse(self.out);
  EXPECT_DOUBLE_EQ(js["classes"]["pso"]["kappa"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(js["classes"]["pso"]["f1"].get<double>(), 1.0);
  CliRun bad = Regard("events " + path.string() + " --mapping " + mapping +
                      " --method adaptive --set pursuit_border=2 --out " + out);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.out.find("pursuit_border: must be between 0 and 1"), std::string::npos) << bad.out;
}

TEST(Cli, EventsWritesTsvAndSidecarAndAgreementReadsCoders) {
  REGARD_DATA_OR_SKIP(path, "andersson2017/img/TL20_img_konijntjes_labelled_MN.tsv");
  const std::string mapping =
      (regard::testing::SourceDir() / "bench/data/andersson2017.format.yaml").string();
  auto dir = regard::testing::TempDir();
  const std::string out = (dir / "e.tsv").string();
  CliRun e = Regard("events " + path.string() + " --mapping " + mapping +
                    " --preset tobii-ivt --set threshold_deg_s=35 --out " + out);
  ASSERT_EQ(e.code, 0) << e.out;
  auto side = nlohmann::json::parse(regard::testing::ReadGunzip(dir / "e.json"));
  EXPECT_EQ(side["preset"], "tobii-ivt");
  EXPECT_EQ(side["options"]["threshold_deg_s"], 35.0);
  EXPECT_EQ(side["samples"], 4988);
  EXPECT_GT(side["counts"]["fixation"].get<int>(), 10);
  CliRun a = Regard("agreement " + path.string() + " --mapping " + mapping +
                    " --labels label --preset tobii-ivt --json");
  ASSERT_EQ(a.code, 0) << a.out;
  auto j = nlohmann::json::parse(a.out);
  EXPECT_GT(j["classes"]["fixation"]["kappa"].get<double>(), 0.6);
  // Against its own events.tsv the same setting agrees perfectly; another setting does not.
  CliRun self = Regard("agreement " + path.string() + " --mapping " + mapping + " --events " + out +
                       " --preset tobii-ivt --set threshold_deg_s=35 --json");
  ASSERT_EQ(self.code, 0) << self.out;
  auto js = nlohmann::json::parse(self.out);
  EXPECT_DOUBLE_EQ(js["classes"]["fixation"]["kappa"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(js["classes"]["fixation"]["f1"].get<double>(), 1.0);
  CliRun other = Regard("agreement " + path.string() + " --mapping " + mapping + " --events " + out +
                        " --preset salvucci --json");
  ASSERT_EQ(other.code, 0) << other.out;
  EXPECT_LT(nlohmann::json::parse(other.out)["classes"]["fixation"]["kappa"].get<double>(), 1.0);
  CliRun bad = Regard("events " + path.string() + " --mapping " + mapping +
                      " --preset tobii-ivt --set thresh=1 --out " + out);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("--set thresh: unknown option for ivt"), std::string::npos) << bad.out;
}

TEST(Cli, InspectsARealRecording) {
  REGARD_DATA_OR_SKIP(path, "eyelink/mono500.asc.gz");
  CliRun r = Regard("inspect " + path.string() + " --json --screen 0.38 0.30 1024 768 0.67");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"], 1834);
  EXPECT_EQ(j["vendor_events"]["fixations"], 12);
  EXPECT_EQ(j["vendor_events"]["saccades"], 8);
  EXPECT_TRUE(j["eyes"]["left"]["precision_rms_s2s_deg"].is_number());
}

TEST(Cli, SceneReportsTargetsUvsAndRefusesBrokenFiles) {
  REGARD_DATA_OR_SKIP(box, "gltf-assimp-testmodels/glTF2/BoxTextured-glTF/BoxTextured.gltf");
  const auto images = regard::testing::TempDir() / "uv";
  CliRun r = Regard("scene " + box.string() + " --json --uv-images " + images.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["triangles"], 12);
  EXPECT_EQ(j["nodes"], 2);
  EXPECT_DOUBLE_EQ(j["bounds_m"]["size"][0].get<double>(), 1.0);
  ASSERT_EQ(j["targets"].size(), 1u);
  EXPECT_NEAR(j["targets"][0]["uv_outside_share"].get<double>(), 5.0 / 6.0, 1e-9);
  EXPECT_TRUE(std::filesystem::exists(j["targets"][0]["uv_image"].get<std::string>()));
  // A target pattern with a typo, and a file whose nodes form a cycle: exit 1 and a message.
  CliRun typo = Regard("scene " + box.string() + " --targets 'Bx*'");
  EXPECT_EQ(typo.code, 1);
  EXPECT_NE(typo.out.find("'Bx*' matches no node"), std::string::npos) << typo.out;
  REGARD_DATA_OR_SKIP(cycle, "gltf-assimp-testmodels/glTF2/RecursiveNodes/RecursiveNodes.gltf");
  CliRun c = Regard("scene " + cycle.string());
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.out.find("its own ancestor"), std::string::npos) << c.out;
}

// A scene whose buffer and image lie in a sibling folder (as asset packs ship them) is refused until
// that folder is named with --resource-folder.
TEST(Cli, ASceneReadsExternalFilesOnlyFromFoldersItIsGiven) {
  REGARD_DATA_OR_SKIP(box, "gltf-assimp-testmodels/glTF2/BoxTextured-glTF/BoxTextured.gltf");
  namespace fs = std::filesystem;
  const auto dir = regard::testing::TempDir();
  fs::create_directories(dir / "scene"), fs::create_directories(dir / "assets");
  for (const char* f : {"BoxTextured0.bin", "CesiumLogoFlat.png"})
    fs::copy_file(box.parent_path() / f, dir / "assets" / f);
  std::ifstream in(box);
  nlohmann::json doc = nlohmann::json::parse(in);
  doc["buffers"][0]["uri"] = "../assets/BoxTextured0.bin";
  doc["images"][0]["uri"] = "../assets/CesiumLogoFlat.png";
  const std::string gltf = (dir / "scene" / "box.gltf").string();
  std::ofstream(gltf) << doc.dump();
  const CliRun refused = Regard("scene " + gltf);
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.out.find("buffers[0].uri: "), std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("lies outside the folder"), std::string::npos) << refused.out;
  const CliRun given = Regard("scene " + gltf + " --json --resource-folder " + (dir / "assets").string());
  ASSERT_EQ(given.code, 0) << given.out;
  EXPECT_EQ(nlohmann::json::parse(given.out)["triangles"], 12);
  const CliRun missing = Regard("scene " + gltf + " --resource-folder " + (dir / "asets").string());
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.out.find("asets"), std::string::npos) << missing.out;
}

TEST(Cli, GazeWritesPointsOfRegardAndNamesWhatIsMissing) {
  REGARD_DATA_OR_SKIP(pupil, "pupil-core-tutorials/tutorial10_export/gaze_positions.csv");
  const auto dir = regard::testing::TempDir();
  const std::string out = (dir / "por.tsv").string();
  // Eye-in-head data without a head pose cannot reach a scene.
  CliRun none = Regard("gaze " + pupil.string() + " --method vergence --out " + out);
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.out.find("has no head pose"), std::string::npos) << none.out;
  CliRun noscene = Regard("gaze " + pupil.string() + " --method raycast --head-fixed --out " + out);
  EXPECT_EQ(noscene.code, 1);
  EXPECT_NE(noscene.out.find("--method raycast needs --scene"), std::string::npos) << noscene.out;
  // Vergence in the head frame: every sample with both eyes gets a point.
  CliRun v = Regard("gaze " + pupil.string() + " --method vergence --head-fixed --out " + out);
  ASSERT_EQ(v.code, 0) << v.out;
  EXPECT_NE(v.out.find("events      1476 located of 1487"), std::string::npos) << v.out;
  const std::string tsv = regard::testing::ReadGunzip(out);
  EXPECT_NE(tsv.find("\tvergence\tn/a\tn/a\n"), std::string::npos);
  // The events.tsv it wrote is an input too: ray casting it against a 1 m box centred on the head
  // frame's origin, every ray from inside meets the inside of a (one-sided) face — a head inside
  // an object — and is flagged, not placed on the box.
  REGARD_DATA_OR_SKIP(box, "gltf-assimp-testmodels/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb");
  CliRun r = Regard("gaze " + out + " --scene " + box.string() + " --head-fixed --out " +
                    (dir / "por2.tsv").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("events      0 located of 1487 (0 on an object; 0 without head pose, 0 rays hit "
                       "nothing, 1487 met a surface from behind"),
            std::string::npos)
      << r.out;
  EXPECT_NE(regard::testing::ReadGunzip(dir / "por2.tsv").find("\tback face\tn/a\tn/a\n"), std::string::npos);
  // The same figures as JSON.
  const nlohmann::json j = RegardJson("gaze " + out + " --scene " + box.string() +
                                      " --head-fixed --json --out " + (dir / "por3.tsv").string());
  EXPECT_EQ(j["events"]["total"], 1487);
  EXPECT_EQ(j["events"]["back_face"], 1487);
  EXPECT_EQ(j["events"]["located"], 0);
  EXPECT_EQ(j["out"], (dir / "por3.tsv").string());
}

TEST(Cli, BakeWritesExrAndPngPerTargetAndRefusesEventsWithoutPoints) {
  // The demo's pipeline on its own room: simulate, detect, locate, bake.
  const auto dir = regard::testing::TempDir();
  const std::string room = (regard::testing::SourceDir() / "examples/room.gltf").string();
  const std::string rec = (dir / "gazedata.gz").string(), ev = (dir / "events.tsv").string(),
                    por = (dir / "por.tsv").string(), out = (dir / "attention").string();
  ASSERT_EQ(Regard("simulate " + rec + " --format tobii-g3 --duration 10 --seed 3").code, 0);
  ASSERT_EQ(Regard("events " + rec + " --preset tobii-ivt --out " + ev).code, 0);
  CliRun none = Regard("bake --scene " + room + " --events " + ev + " --out " + out);
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.out.find("no event has a point of regard (run regard gaze on it first)"), std::string::npos)
      << none.out;
  ASSERT_EQ(Regard("gaze " + ev + " --scene " + room + " --head-fixed --out " + por).code, 0);
  CliRun b = Regard("bake --scene " + room + " --events " + por +
                    " --targets 'Poster.*' --resolution 128 --out " + out);
  ASSERT_EQ(b.code, 0) << b.out;
  for (const char* t : {"Poster.A", "Poster.B", "Poster.C"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "attention" / (std::string(t) + ".exr"))) << t;
    EXPECT_TRUE(std::filesystem::exists(dir / "attention" / (std::string(t) + ".png"))) << t;
  }
  // As JSON: each target's figures and files, the events' counts.
  const nlohmann::json bj =
      RegardJson("bake --scene " + room + " --events " + por +
                 " --targets 'Poster.*' --resolution 128 --json --out " + (dir / "again").string());
  ASSERT_EQ(bj["targets"].size(), 3u);
  EXPECT_EQ(bj["targets"][0]["name"], "Poster.A");
  EXPECT_GT(bj["targets"][0]["peak_s"].get<double>(), 0);
  EXPECT_EQ(bj["targets"][0]["exr"], (dir / "again" / "Poster.A").string() + ".exr");
  EXPECT_GT(bj["events"]["painted"].get<int>(), 5);
  EXPECT_EQ(bj["events"]["files"], 1);
  EXPECT_EQ(bj["scene"], (dir / "again" / "scene_attention.glb").string());
  // The room written back with the three posters' heat maps as emissive layers.
  CliRun glb = Regard("scene " + (dir / "attention" / "scene_attention.glb").string() + " --json");
  ASSERT_EQ(glb.code, 0) << glb.out;
  const auto j = nlohmann::json::parse(glb.out);
  EXPECT_EQ(j["nodes"], 5);
  EXPECT_EQ(j["meshes"], 5 + 3);  // a copy of each poster's mesh carries the new material
  EXPECT_EQ(j["materials"], 3);   // the room had none: one per poster
  EXPECT_EQ(j["triangles"], 30);
  CliRun typo = Regard("bake --scene " + room + " --events " + por + " --colormap virdis --out " + out);
  EXPECT_EQ(typo.code, 1);
  EXPECT_NE(typo.out.find("expected viridis"), std::string::npos) << typo.out;
  // A folder another process writes into is refused, and nothing in it is touched.
  const auto before = std::filesystem::last_write_time(dir / "attention" / "Poster.A.exr");
  {
    auto held = regard::FolderLock::Acquire(out, "regard run elsewhere.yaml");
    ASSERT_TRUE(held.ok()) << held.status().ToString();
    CliRun busy = Regard("bake --scene " + room + " --events " + por +
                         " --targets 'Poster.*' --resolution 128 --out " + out);
    EXPECT_EQ(busy.code, 1);
    EXPECT_NE(busy.out.find("another regard process is writing into this folder"), std::string::npos)
        << busy.out;
    EXPECT_NE(busy.out.find("regard run elsewhere.yaml"), std::string::npos) << busy.out;
  }
  EXPECT_EQ(std::filesystem::last_write_time(dir / "attention" / "Poster.A.exr"), before);
}

// Long commands say on stderr what they are doing (REGARD_PROGRESS=all: every step at once, with its
// final count); off: nothing, and stdout is the same either way.
TEST(Cli, CommandsReportTheirStepsAndCountsOnStderr) {
  const auto dir = regard::testing::TempDir();
  const std::string room = (regard::testing::SourceDir() / "examples/room.gltf").string();
  const std::string rec = (dir / "gazedata.gz").string(), ev = (dir / "events.tsv").string(),
                    por = (dir / "por.tsv").string(), out = (dir / "attention").string();
  ASSERT_EQ(Regard("simulate " + rec + " --format tobii-g3 --duration 20 --rate 50 --seed 4").code, 0);
  ::setenv("REGARD_PROGRESS", "all", 1);
  const CliRun events = Regard("events " + rec + " --preset tobii-ivt --out " + ev);
  EXPECT_EQ(events.code, 0) << events.out;
  EXPECT_NE(events.out.find("reading " + rec + ": "), std::string::npos) << events.out;
  EXPECT_NE(events.out.find("detecting events in 1000 samples: "), std::string::npos) << events.out;
  ASSERT_EQ(Regard("gaze " + ev + " --scene " + room + " --head-fixed --out " + por).code, 0);
  const CliRun bake = Regard("bake --scene " + room + " --events " + por +
                             " --targets 'Poster.*' --resolution 64 --out " + out);
  ::setenv("REGARD_PROGRESS", "off", 1);
  const CliRun quiet = Regard("bake --scene " + room + " --events " + por +
                              " --targets 'Poster.*' --resolution 64 --out " + out);
  ::unsetenv("REGARD_PROGRESS");
  ASSERT_EQ(bake.code, 0) << bake.out;
  // Every event of the file is counted once: as many as the summary line says the file holds.
  const std::size_t of = bake.out.find(" with a point of regard of ");
  ASSERT_NE(of, std::string::npos) << bake.out;
  const std::string total = bake.out.substr(of + 27, bake.out.find(' ', of + 27) - of - 27);
  EXPECT_GT(std::stoi(total), 10);
  EXPECT_NE(bake.out.find("baking " + total + " events: " + total + " of " + total + " (100 %)"),
            std::string::npos)
      << bake.out;
  for (const char* step :
       {"loading ", "preparing the texel surfaces of 3 target(s)", "writing 3 textures to "})
    EXPECT_NE(bake.out.find(step), std::string::npos) << step;
  EXPECT_EQ(quiet.out.find("baking "), std::string::npos) << quiet.out;
  EXPECT_EQ(quiet.out.find("loading "), std::string::npos) << quiet.out;
}

// A bake that cannot fit is refused with its figure before it starts; an allocation that fails
// anyway (under ulimit -v) is reported as such, not an abort.
TEST(Cli, ABakeTooLargeIsRefusedAndRunningOutOfMemoryIsSaidPlainly) {
  const auto dir = regard::testing::TempDir();
  const std::string room = (regard::testing::SourceDir() / "examples/room.gltf").string();
  const std::string rec = (dir / "gazedata.gz").string(), ev = (dir / "events.tsv").string(),
                    por = (dir / "por.tsv").string(), out = (dir / "attention").string();
  ASSERT_EQ(Regard("simulate " + rec + " --format tobii-g3 --duration 5 --seed 3").code, 0);
  ASSERT_EQ(Regard("events " + rec + " --preset tobii-ivt --out " + ev).code, 0);
  ASSERT_EQ(Regard("gaze " + ev + " --scene " + room + " --head-fixed --out " + por).code, 0);
  CliRun big =
      Regard("bake --scene " + room + " --events " + por + " --resolution 16384 --max-memory 4 --out " + out);
  EXPECT_EQ(big.code, 1);
  EXPECT_NE(big.out.find(" GB, more than the 4.0 GB allowed; lower the resolution"), std::string::npos)
      << big.out;
  EXPECT_FALSE(std::filesystem::exists(out));
#if !defined(__SANITIZE_ADDRESS__)  // AddressSanitizer's shadow memory does not live under ulimit -v
  const std::string cmd = "bash -c 'ulimit -v 3000000; " + std::string(REGARD_CLI) + " bake --scene " + room +
                          " --events " + por + " --resolution 16384 --max-memory 100 --out " + out + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text(8192, '\0');
  text.resize(std::fread(text.data(), 1, text.size(), p));
  const int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status)) << text;  // not killed by an abort
  EXPECT_EQ(WEXITSTATUS(status), 1) << text;
  EXPECT_NE(text.find("regard bake: out of memory: an allocation failed after the process had used "),
            std::string::npos)
      << text;
#endif
}

TEST(Cli, SynthSceneThenPerViewerBakeSumsTheViewersAndRecordsItsInputs) {
  const auto dir = regard::testing::TempDir() / "per_viewer";
  std::filesystem::create_directories(dir);
  const std::string shelf = (dir / "shelf.glb").string();
  const std::string a = (dir / "anna" / "events.tsv").string(), b = (dir / "ben.tsv").string();
  CliRun s1 = Regard("synth-scene " + shelf +
                     " --bays 1 --products 12 --occluder lattice --looks 60 --seed 5 "
                     "--looks-out " +
                     a);
  ASSERT_EQ(s1.code, 0) << s1.out;
  EXPECT_NE(s1.out.find("12 products"), std::string::npos) << s1.out;
  EXPECT_NE(s1.out.find("60 fixations"), std::string::npos) << s1.out;
  // The same seed writes the same scene: the second viewer's looks (another seed) fit it.
  ASSERT_EQ(Regard("synth-scene " + shelf +
                   " --bays 1 --products 12 --occluder lattice --looks 40 --seed 5 "
                   "--looks-out " +
                   b)
                .code,
            0);
  const std::string out = (dir / "attention").string();
  CliRun bake =
      Regard("bake --scene " + shelf + " --events " + a + " " + b +
             " --per-viewer --targets 'product_*' --visibility shadowmap --resolution 64 --out " + out);
  ASSERT_EQ(bake.code, 0) << bake.out;
  EXPECT_NE(bake.out.find("in 2 file(s)"), std::string::npos) << bake.out;
  // The first product: the sum's raw values are anna's plus ben's.
  std::string target;
  for (const auto& e : std::filesystem::directory_iterator(dir / "attention"))
    if (e.path().extension() == ".exr") target = std::max(target, e.path().filename().string());
  ASSERT_FALSE(target.empty());
  auto sum = regard::heatmap::ReadAttentionExr((dir / "attention" / target).string());
  auto anna = regard::heatmap::ReadAttentionExr((dir / "attention" / "viewers" / "anna" / target).string());
  auto ben = regard::heatmap::ReadAttentionExr((dir / "attention" / "viewers" / "ben" / target).string());
  ASSERT_TRUE(sum.ok() && anna.ok() && ben.ok());
  double total = 0;
  for (std::size_t i = 0; i < sum->values.size(); ++i) {
    EXPECT_NEAR(sum->values[i], anna->values[i] + ben->values[i], 1e-6 * (1 + sum->values[i]));
    total += sum->values[i];
  }
  EXPECT_GT(total, 0.0);
  EXPECT_EQ(sum->metadata["viewers"], "anna,ben");
  EXPECT_EQ(anna->metadata["viewers"], "anna");
  EXPECT_EQ(sum->metadata["visibility"], "shadowmap");
  const std::string hash = sum->metadata["inputs_hash"];
  EXPECT_EQ(hash.size(), 16u);
  EXPECT_NE(sum->metadata["settings"].find("resolution=64"), std::string::npos);
  // Another setting, another hash.
  ASSERT_EQ(Regard("bake --scene " + shelf + " --events " + a + " " + b +
                   " --targets 'product_*' --visibility shadowmap --resolution 32 --out " + out)
                .code,
            0);
  auto again = regard::heatmap::ReadAttentionExr((dir / "attention" / target).string());
  ASSERT_TRUE(again.ok());
  EXPECT_NE(again->metadata["inputs_hash"], hash);
  // Files of one name in the participants' folders (participants/*/por.tsv) are the folders'
  // viewers, each in its own folder; where folders clash too, --viewer-ids names them, and without
  // it nothing is written.
  for (const char* who : {"p1", "p2"}) {
    std::filesystem::create_directories(dir / "participants" / who);
    std::filesystem::copy_file(std::string(who) == std::string("p1") ? a : b,
                               dir / "participants" / who / "por.tsv");
  }
  const std::string p1 = (dir / "participants" / "p1" / "por.tsv").string(),
                    p2 = (dir / "participants" / "p2" / "por.tsv").string();
  const std::string folders = (dir / "by_folder").string();
  CliRun by_folder = Regard("bake --scene " + shelf + " --events " + p1 + " " + p2 +
                            " --per-viewer --targets 'product_*' --resolution 16 --out " + folders);
  ASSERT_EQ(by_folder.code, 0) << by_folder.out;
  auto p1_sum = regard::heatmap::ReadAttentionExr((dir / "by_folder" / "viewers" / "p1" / target).string());
  auto p2_sum = regard::heatmap::ReadAttentionExr((dir / "by_folder" / "viewers" / "p2" / target).string());
  ASSERT_TRUE(p1_sum.ok() && p2_sum.ok());
  EXPECT_EQ(p1_sum->metadata["viewers"], "p1");
  EXPECT_EQ(p2_sum->metadata["viewers"], "p2");
  EXPECT_FALSE(std::filesystem::exists(dir / "by_folder" / "viewers" / "por"));
  const std::string same = (dir / "same").string();
  CliRun clash = Regard("bake --scene " + shelf + " --events " + p1 + " " + p1 +
                        " --per-viewer --targets 'product_*' --resolution 16 --out " + same);
  EXPECT_EQ(clash.code, 1);
  EXPECT_NE(clash.out.find("two files would both be viewer 'por'"), std::string::npos) << clash.out;
  EXPECT_FALSE(std::filesystem::exists(same));
  CliRun named =
      Regard("bake --scene " + shelf + " --events " + p1 + " " + p1 +
             " --per-viewer --viewer-ids first second --targets 'product_*' --resolution 16 --out " + same);
  ASSERT_EQ(named.code, 0) << named.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "same" / "viewers" / "second" / target));
  CliRun too_few = Regard("bake --scene " + shelf + " --events " + p1 + " " + p2 +
                          " --viewer-ids first --targets 'product_*' --resolution 16 --out " + same);
  EXPECT_EQ(too_few.code, 1);
  EXPECT_NE(too_few.out.find("--viewer-ids: 1 id(s) for 2 events file(s)"), std::string::npos) << too_few.out;
  // A missing events file and an impossible shelf are named.
  CliRun missing = Regard("bake --scene " + shelf + " --events " + a + " " + (dir / "nobody.tsv").string() +
                          " --out " + out);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.out.find("nobody.tsv"), std::string::npos) << missing.out;
  CliRun crowded = Regard("synth-scene " + (dir / "x.glb").string() + " --bays 1 --products 500");
  EXPECT_EQ(crowded.code, 1);
  EXPECT_NE(crowded.out.find("products: must be in [0, 65]"), std::string::npos) << crowded.out;
  // Pictures of the last bake: the scene and the two most attended products; a camera that is not
  // six numbers and a folder without the textures are named.
  const std::string pics = (dir / "pics").string();
  CliRun bad_camera = Regard("render --scene " + shelf + " --attention " + out +
                             " --targets 'product_*' --camera 1,2,x,0,0,0 --out " + pics);
  EXPECT_EQ(bad_camera.code, 1);
  EXPECT_NE(bad_camera.out.find("--camera '1,2,x,0,0,0': 'x' is not a number"), std::string::npos)
      << bad_camera.out;
  CliRun no_textures = Regard("render --scene " + shelf + " --attention " + (dir / "nothing").string() +
                              " --targets 'product_*' --out " + pics);
  EXPECT_EQ(no_textures.code, 1);
  EXPECT_NE(no_textures.out.find(": no attention texture for target product_"), std::string::npos)
      << no_textures.out;
#if REGARD_WITH_GL
  CliRun render = Regard("render --scene " + shelf + " --attention " + out +
                         " --targets 'product_*' --per-target 2 --width 320 --height 200 --out " + pics);
  ASSERT_EQ(render.code, 0) << render.out;
  std::size_t pictures = 0;
  for (const auto& e : std::filesystem::directory_iterator(pics)) {
    auto im = regard::heatmap::ReadRenderPng(e.path().string());
    ASSERT_TRUE(im.ok()) << im.status().ToString();
    EXPECT_EQ(im->width, 320);
    EXPECT_EQ(im->height, 200);
    ++pictures;
  }
  EXPECT_EQ(pictures, 3u);
  EXPECT_TRUE(std::filesystem::exists(dir / "pics" / "scene.png"));
  // The colour bar sits in the lower right corner: without it the rest of the picture is the same.
  const std::string bare = (dir / "bare").string();
  ASSERT_EQ(
      Regard("render --scene " + shelf + " --attention " + out +
             " --targets 'product_*' --per-target 0 --width 320 --height 200 --no-color-bar --out " + bare)
          .code,
      0);
  auto with = regard::heatmap::ReadRenderPng((dir / "pics" / "scene.png").string());
  auto without = regard::heatmap::ReadRenderPng((dir / "bare" / "scene.png").string());
  ASSERT_TRUE(with.ok() && without.ok());
  std::size_t corner = 0, elsewhere = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 320; ++x)
      for (int c = 0; c < 3; ++c)
        if (with->rgba[4 * (static_cast<std::size_t>(y) * 320 + x) + c] !=
            without->rgba[4 * (static_cast<std::size_t>(y) * 320 + x) + c]) {
          (x >= 160 && y >= 120 ? corner : elsewhere) += 1;
          break;
        }
  EXPECT_GT(corner, 1000u);
  EXPECT_EQ(elsewhere, 0u);
  CliRun sepia =
      Regard("render --scene " + shelf + " --attention " + out + " --scene-colors sepia --out " + bare);
  EXPECT_EQ(sepia.code, 1);
  EXPECT_NE(sepia.out.find("--scene-colors 'sepia': expected grey or original"), std::string::npos)
      << sepia.out;
#endif
}

}  // namespace

TEST(Cli, BenchWritesTablesAndNamesAnUnknownTradeOff) {
  const std::string out = (regard::testing::TempDir() / "bench").string();
  CliRun unknown = Regard("bench --quick --only cutof --out " + out);
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.out.find("no trade-off 'cutof' (expected one of: resolution, visibility, cutoff, baker, "
                             "detectors, por, dwell, triangles, targets, savings, savings-large)"),
            std::string::npos)
      << unknown.out;
  CliRun quick = Regard("bench --quick --only cutoff --out " + out);
  ASSERT_EQ(quick.code, 0) << quick.out;
  EXPECT_NE(quick.out.find("k = 3"), std::string::npos) << quick.out;
  EXPECT_NE(quick.out.find("machine     "), std::string::npos) << quick.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/cutoff.csv"));
  EXPECT_TRUE(std::filesystem::exists(out + "/bench.json"));
}

// simulate-study --conditions: trials that take the conditions in turn, a trials table and a
// comparison within participants in the study file; a bad preference is named.
TEST(Cli, SimulateStudyWithConditionsWritesItsTrialsAndTheirComparison) {
  auto dir = regard::testing::TempDir();
  const std::string shelf = (dir / "shelf.glb").string();
  ASSERT_EQ(Regard("synth-scene " + shelf + " --bays 1 --products 12 --label-resolution 32").code, 0);
  CliRun sim = Regard("simulate-study --scene " + shelf + " --out " + (dir / "study").string() +
                      " --per-group 1 --duration 12 --conditions A B:jar:8 --trial-s 4");
  ASSERT_EQ(sim.code, 0) << sim.out;
  const std::string trials = regard::testing::ReadGunzip(dir / "study" / "trials.csv");
  EXPECT_EQ(trials.substr(0, trials.find('\n')), "participant,trial,condition,start_s,end_s");
  EXPECT_NE(trials.find("expert-01,2,B,15.750,19.750\n"), std::string::npos) << trials;
  EXPECT_NE(trials.find("novice-01,3,A,19.750,23.750\n"), std::string::npos) << trials;
  const std::string study = regard::testing::ReadGunzip(dir / "study" / "study.yaml");
  EXPECT_NE(study.find("  trials: {table: trials.csv}"), std::string::npos) << study;
  EXPECT_NE(study.find("  - {conditions: [A, B]}"), std::string::npos) << study;
  CliRun bad = Regard("simulate-study --scene " + shelf + " --out " + (dir / "bad").string() +
                      " --conditions A B:jar:x");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("--conditions B:jar:x: the preference after the second ':' is not a number"),
            std::string::npos)
      << bad.out;
}

TEST(Cli, RunAStudyThenRunItAgainAndReportATypoWithItsLine) {
  auto dir = regard::testing::TempDir();
  const std::string shelf = (dir / "shop" / "shelf.glb").string();  // the folder is created
  ASSERT_EQ(Regard("synth-scene " + shelf + " --bays 1 --products 12 --label-resolution 32").code, 0);
  CliRun sim = Regard("simulate-study --scene " + shelf + " --out " + (dir / "study").string() +
                      " --per-group 2 --duration 8 --seed 4");
  ASSERT_EQ(sim.code, 0) << sim.out;
  EXPECT_NE(sim.out.find("participant expert-02"), std::string::npos) << sim.out;
  const std::string study = (dir / "study" / "study.yaml").string(), out = (dir / "results").string();
  CliRun run = Regard("run " + study + " --out " + out, [&] { std::filesystem::remove_all(out); });
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("4 of 4 participants done (0 unchanged), 0 failed"), std::string::npos) << run.out;
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / "index.html"));
  CliRun again = Regard("run " + study + " --out " + out);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("4 of 4 participants done (4 unchanged)"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("index.html (unchanged)"), std::string::npos) << again.out;
  // Progress goes to stderr, stdout keeps the results; drawn as on a terminal (REGARD_PROGRESS=tty),
  // each redrawn line fits the terminal's width and the summary's steps have their own counts.
  const std::string err = (dir / "progress.txt").string();
  ::setenv("REGARD_PROGRESS", "tty", 1);
  ::setenv("COLUMNS", "60", 1);
  std::filesystem::remove_all(out);
  const CliRun drawn = RegardOnce("run " + study + " --out " + out, err);
  ::unsetenv("REGARD_PROGRESS");
  ::unsetenv("COLUMNS");
  ASSERT_EQ(drawn.code, 0) << drawn.out;
  EXPECT_NE(drawn.out.find("4 of 4 participants done"), std::string::npos) << drawn.out;
  EXPECT_EQ(drawn.out.find("expert-01"), std::string::npos) << "no progress on stdout: " << drawn.out;
  const std::string progress = regard::testing::ReadGunzip(err);
  std::size_t lines = 0;
  std::stringstream in(progress);
  for (std::string line; std::getline(in, line, '\r');) {
    if (line.find("\033[K") != std::string::npos) line.erase(line.find("\033[K"));
    if (line.empty() || line == "\n") continue;
    ++lines;
    EXPECT_LE(line.size(), 59u) << line;
  }
  EXPECT_GE(lines, 4u * 4u) << progress;  // a line per participant stage, then the summary's steps
  EXPECT_NE(progress.find("subgroups 3/3"), std::string::npos) << progress;
  EXPECT_NE(progress.find("comparisons 1/1"), std::string::npos) << progress;
  const nlohmann::json j = RegardJson("run " + study + " --out " + out + " --json");
  ASSERT_EQ(j["participants"].size(), 4u);
  EXPECT_EQ(j["failed"], 0);
  EXPECT_EQ(j["participants"][0]["status"], "ok");
  EXPECT_GT(j["participants"][0]["fixations"].get<int>(), 5);
  EXPECT_EQ(j["participants"][0]["unchanged"]["bake"], true);
  EXPECT_EQ(j["report"], out + "/index.html");
  EXPECT_EQ(j["summary_unchanged"], true);
  // A typo in the study file: exit 1, the file, line and key, nothing run.
  auto text = regard::testing::ReadGunzip(study);
  const std::size_t at = text.find("baker: {visibility: exact}");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 26, "baker: {visibilty: exact}");
  regard::testing::WriteFile(dir / "study" / "typo.yaml", text);
  CliRun typo = Regard("run " + (dir / "study" / "typo.yaml").string() + " --out " + out);
  EXPECT_EQ(typo.code, 1);
  const auto line = std::count(text.begin(), text.begin() + static_cast<long>(at), '\n') + 1;
  EXPECT_NE(typo.out.find("typo.yaml:" + std::to_string(line) + ":11: pipeline.baker.visibilty: unknown key"),
            std::string::npos)
      << typo.out;
  EXPECT_NE(typo.out.find("did you mean 'visibility'?"), std::string::npos) << typo.out;
}

// regard track-markers on a rendered video with planted poses: the head poses it writes are a pose
// file that regard gaze reads, each within millimetres of the truth; bad input is named.
TEST(Cli, TrackMarkersWritesHeadPosesOfTheRenderedWalk) {
  namespace tr = regard::tracking;
  auto dir = regard::testing::TempDir();
  std::string markers = "markers:\n";
  int id = 0;
  for (double y : {1.3, 1.9})
    for (double x : {-0.8, 0.0, 0.8})
      markers += "  - {family: apriltag36h11, id: " + std::to_string(id++) + ", centre: [" +
                 std::to_string(x) + ", " + std::to_string(y) +
                 ", -3.5], normal: [0, 0, 1], up: [0, 1, 0], side_m: 0.15}\n";
  regard::testing::WriteFile(dir / "markers.yaml", markers);
  regard::testing::WriteFile(dir / "camera.yaml",
                             "width: 1280\nheight: 720\nfx: 900\nfy: 900\ncx: 639.5\ncy: 359.5\n");
  auto map = tr::ReadMarkerMap((dir / "markers.yaml").string());
  ASSERT_TRUE(map.ok()) << map.status().message();
  tr::CameraIntrinsics cam;
  cam.width = 1280, cam.height = 720, cam.fx = cam.fy = 900, cam.cx = 639.5, cam.cy = 359.5;
  // 20 frames at 30/s: walking 0.3 m/s to the right, 3.8 m from the wall, turning slowly left.
  std::vector<regard::Rigid3d> heads, cameras;
  for (int i = 0; i < 20; ++i) {
    const double t = i / 30.0;
    heads.push_back({glm::angleAxis(regard::DegToRad(6 * t - 3), regard::Vec3d(0, 1, 0)),
                     regard::Vec3d(-0.1 + 0.3 * t, 1.6, 0.3)});
    cameras.push_back(heads.back() * tr::HeadFromCamera());
  }
  ASSERT_TRUE(tr::WriteMarkerVideo((dir / "walk.mkv").string(), *map, cam, cameras, 30).ok());
  const std::string out = (dir / "out").string();
  CliRun run = Regard("track-markers " + (dir / "walk.mkv").string() + " --markers " +
                      (dir / "markers.yaml").string() + " --intrinsics " + (dir / "camera.yaml").string() +
                      " --out " + out + " --overlay " + (dir / "overlay.mp4").string());
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("poses       20 ok (100.0%; 20 smoothed"), std::string::npos) << run.out;
  EXPECT_GT(std::filesystem::file_size(dir / "overlay.mp4"), 10000u);
  auto poses = regard::scene::ReadPoseFile(out + "/head_poses.csv", {});
  ASSERT_TRUE(poses.ok()) << poses.status().message();
  ASSERT_EQ(poses->count("head"), 1u);
  const regard::scene::TimedPoses& head = poses->at("head");
  ASSERT_EQ(head.time.size(), 20u);
  for (std::size_t i = 0; i < 20; ++i) {
    EXPECT_NEAR(static_cast<double>(head.time[i]), static_cast<double>(i) / 30 * 1e9, 1e6);
    EXPECT_LT(glm::distance(head.world_from_node[i].translation, heads[i].translation), 0.005) << i;
  }
  const std::string frames = regard::testing::ReadGunzip(dir / "out" / "frames.csv");
  EXPECT_EQ(std::count(frames.begin(), frames.end(), '\n'), 21);
  EXPECT_EQ(frames.substr(0, frames.find('\n')),
            "frame,time_ns,status,markers,seen,rms_px,smoothed,resolved,px,py,pz,qx,qy,qz,qw");
  EXPECT_NE(frames.find("\n0,0,ok,6,6,"), std::string::npos) << frames.substr(0, 300);
  // A camera of another size than the video, and no marker map at all.
  regard::testing::WriteFile(dir / "small.yaml",
                             "width: 640\nheight: 360\nfx: 450\nfy: 450\ncx: 319.5\ncy: 179.5\n");
  CliRun small = Regard("track-markers " + (dir / "walk.mkv").string() + " --markers " +
                        (dir / "markers.yaml").string() + " --intrinsics " + (dir / "small.yaml").string() +
                        " --out " + out);
  EXPECT_EQ(small.code, 1);
  EXPECT_NE(small.out.find("the camera's intrinsics are for 640 x 360 pixels, the video is 1280 x 720"),
            std::string::npos)
      << small.out;
  // The map from the video: three of the six markers known (two of the lower row, the upper middle),
  // the other three placed.
  std::string three = "markers:\n";
  for (std::size_t i : {0, 2, 4}) {
    const tr::Marker& m = map->markers[i];
    three += "  - {family: apriltag36h11, id: " + std::to_string(m.id) + ", corners: [";
    for (std::size_t k = 0; k < 4; ++k)
      three += std::string(k ? ", " : "") + "[" + regard::ExactText(m.corners[k].x) + ", " +
               regard::ExactText(m.corners[k].y) + ", " + regard::ExactText(m.corners[k].z) + "]";
    three += "]}\n";
  }
  regard::testing::WriteFile(dir / "three.yaml", three);
  CliRun mapped =
      Regard("map-markers " + (dir / "walk.mkv").string() + " --markers " + (dir / "three.yaml").string() +
             " --intrinsics " + (dir / "camera.yaml").string() + " --out " + (dir / "built.yaml").string());
  ASSERT_EQ(mapped.code, 0) << mapped.out;
  EXPECT_NE(mapped.out.find("placed      3 new markers (1 3 5)"), std::string::npos) << mapped.out;
  auto built = tr::ReadMarkerMap((dir / "built.yaml").string());
  ASSERT_TRUE(built.ok()) << built.status().message();
  ASSERT_EQ(built->markers.size(), 6u);
  // Placed where they hang to within their apparent size's precision: the walk's 19 cm seen from 3.8 m
  // hardly triangulates, and a 0.2 px error on a 35 px marker is 2 cm of distance (the tracking tests
  // measure the adjustment on a walk that does: tracking/src/track_test.cc).
  for (int placed : {1, 3, 5})
    EXPECT_LT(glm::distance(built->Find("apriltag36h11", placed)->corners[0],
                            map->Find("apriltag36h11", placed)->corners[0]),
              0.05)
        << placed;
  // The same video holds no ChArUco board to calibrate the camera from.
  CliRun board =
      Regard("calibrate-camera " + (dir / "walk.mkv").string() + " --out " + (dir / "cal.yaml").string());
  EXPECT_EQ(board.code, 1);
  EXPECT_NE(board.out.find("0 of 20 frames showed 12 or more of the board's 24 inner corners"),
            std::string::npos)
      << board.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "cal.yaml"));
  CliRun none = Regard("track-markers " + (dir / "walk.mkv").string() + " --intrinsics " +
                       (dir / "camera.yaml").string() + " --out " + out);
  EXPECT_EQ(none.code, 1);
  EXPECT_NE(none.out.find("give --scene (its marker_<family>_<id> nodes) or --markers"), std::string::npos)
      << none.out;
}
