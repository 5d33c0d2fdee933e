// regard gaze: the 3D point of regard of every sample of a recording (dwell mode) or of every event
// of an events.tsv, by ray casting into a scene, by vergence, or both; and regard calibrate: the
// Ceres fit of per-eye corrections from calibration targets.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "progress.h"
#include "reader_options.h"
#include "regard/fixations/detect.h"
#include "regard/core/events_tsv.h"
#include "regard/gaze/calibration.h"
#include "regard/gaze/por.h"
#include "regard/scene/poses.h"
#include "regard/scene/raycast.h"
#include "regard/scene/targets.h"

namespace regard::app {
namespace {

bool IsEventsTsv(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  return std::getline(f, line) && line.rfind("onset\tduration\ttrial_type", 0) == 0;
}

// The head track of a pose file: the node "head", or the file's only node.
Result<scene::TimedPoses> HeadTrack(const std::string& path, const scene::PoseFileOptions& o) {
  REGARD_ASSIGN_OR_RETURN(auto poses, scene::ReadPoseFile(path, o));
  if (poses.count("head")) return poses.at("head");
  if (poses.size() == 1) return poses.begin()->second;
  std::string names;
  for (const auto& [n, p] : poses) names += (names.empty() ? "" : ", ") + n;
  return InvalidArgument(path + ": no node named 'head' among " + names +
                         " (the head track must be called head)");
}

}  // namespace

void AddGaze(CLI::App& app) {
  struct Args {
    ReaderArgs reader;
    std::string scene, method = "raycast", calibration, out, head_poses, object_poses, eye = "cyclopean",
        registration;
    std::vector<std::string> targets;
    scene::LoadOptions load;
    scene::PoseFileOptions pose_options;
    double animation_start_s = 0, cone_deg = 0, max_depth_m = 10, precision_deg = 0.5;
    bool loop = false, head_fixed = false, json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "gaze", "Estimate the 3D point of regard of each sample (or of each event of an events.tsv)");
  AddReaderOptions(cmd, &args->reader);
  cmd->add_option("--scene", args->scene, "the scene (.gltf/.glb); required for raycast and hybrid");
  cmd->add_option("--method", args->method, "raycast, vergence or hybrid")
      ->check(CLI::IsMember({"raycast", "vergence", "hybrid"}));
  cmd->add_option("--calibration", args->calibration, "per-eye corrections from `regard calibrate` (JSON)");
  cmd->add_option(
      "--head-poses", args->head_poses,
      "world_from_head over time: a pose file (node 'head') or Pupil's head_pose_tracker_poses.csv");
  cmd->add_option("--head-pose-offset-ms", args->pose_options.offset_ms, "added to the pose times");
  cmd->add_option("--head-pose-drift-ppm", args->pose_options.drift_ppm,
                  "clock-rate difference of the pose source");
  cmd->add_option("--pupil-marker-size-m", args->pose_options.pupil_marker_size_m,
                  "edge length of Pupil's head-pose markers, metres");
  AddRegistration(cmd, &args->registration);
  cmd->add_flag(
      "--head-fixed", args->head_fixed,
      "take the head frame as the world frame (a chin rest, head-locked content, or comparing with the "
      "vendor's own 3D gaze point)");
  cmd->add_option("--object-poses", args->object_poses, "tracked poses of scene nodes (a pose file)");
  cmd->add_option("--animation-start-s", args->animation_start_s,
                  "seconds from the recording's first sample at which the glTF animations start");
  cmd->add_flag("--loop", args->loop, "loop the glTF animations");
  cmd->add_option("--targets", args->targets, "name patterns of target nodes (others occlude only)");
  AddResourceFolders(cmd, &args->load);
  cmd->add_option("--cone-deg", args->cone_deg,
                  "angular tolerance: a miss within this angle goes to the nearest target");
  cmd->add_option("--eye", args->eye, "the ray that lands: cyclopean, left or right")
      ->check(CLI::IsMember({"cyclopean", "left", "right"}));
  cmd->add_option("--max-depth-m", args->max_depth_m, "vergence estimates beyond this are flagged");
  cmd->add_option("--precision-deg", args->precision_deg,
                  "per-eye angular precision for the depth uncertainty");
  cmd->add_option("--out", args->out, "the events.tsv to write (points of regard in its por_* columns)")
      ->required();
  cmd->add_flag("--json", args->json, "print the summary as JSON (on stdout; progress and warnings stay on stderr)");
  cmd->callback([args] {
    const char* name = "gaze";
    gaze::PorOptions po;
    gaze::ParsePorMethod(args->method, &po.method);
    gaze::ParseRayEye(args->eye, &po.eye);
    po.vergence.max_depth_m = args->max_depth_m;
    po.vergence.precision_deg = args->precision_deg;
    po.use_cone = args->cone_deg > 0;
    po.cone.tolerance_deg = args->cone_deg;
    if (std::string e = po.Check(); !e.empty())
      return void(g_exit_code = Fail(name, InvalidArgument("options: " + e)));
    if (po.method != gaze::PorMethod::kVergence && args->scene.empty())
      return void(g_exit_code = Fail(name, InvalidArgument("--method " + args->method + " needs --scene")));
    std::optional<gaze::Calibration> cal;
    if (!args->calibration.empty()) {
      auto c = gaze::ReadCalibration(args->calibration);
      if (!c.ok()) return void(g_exit_code = Fail(name, c.status()));
      cal = *c;
      po.correct_depth = cal->has_depth_correction;
      po.depth_alpha = cal->depth_alpha, po.depth_beta = cal->depth_beta;
    }
    if (Status r = ReadRegistration(args->registration, &args->pose_options); !r.ok())
      return void(g_exit_code = Fail(name, r));
    std::optional<scene::TimedPoses> head;
    if (!args->head_poses.empty()) {
      auto h = HeadTrack(args->head_poses, args->pose_options);
      if (!h.ok()) return void(g_exit_code = Fail(name, h.status()));
      head = *h;
    }
    ProgressLine progress;
    // The events: every valid sample of a recording (dwell mode), or an events.tsv as it is.
    std::vector<ViewingEvent> events;
    Timestamp start = 0;
    const std::string& input = args->reader.file;
    if (IsEventsTsv(input)) {
      auto e = ReadEventsTsv(input);
      if (!e.ok()) return void(g_exit_code = Fail(name, e.status()));
      events = std::move(*e);
      if (!events.empty()) start = events.front().start;
      if (head) {
        const std::vector<PoseSample> track = scene::ToPoseSamples(*head);
        for (ViewingEvent& ev : events) ev.world_from_head = HeadPoseAt(track, ev.start + ev.duration / 2);
      }
      if (args->head_fixed)
        for (ViewingEvent& ev : events) ev.world_from_head = Rigid3d{};
      if (cal) gaze::ApplyCalibration(*cal, &events);
    } else {
      auto rec = args->reader.Read(input, &progress);
      if (!rec.ok()) return void(g_exit_code = Fail(name, rec.status()));
      if (head) rec->head_poses = scene::ToPoseSamples(*head);
      if (rec->head_poses.empty() && !args->head_fixed)
        return void(g_exit_code = Fail(
                        name, InvalidArgument(
                                  input + ": the recording has no head pose, so its eye-in-head gaze cannot "
                                          "be placed in the scene: give --head-poses (a pose file or Pupil's "
                                          "head_pose_tracker_poses.csv, or --head-fixed)")));
      if (cal) gaze::ApplyCalibration(*cal, &*rec);
      fixations::AngleOptions ao;
      ao.frame = GazeFrame::kHead;
      auto angles = fixations::ComputeGazeAngles(*rec, ao);
      if (!angles.ok()) return void(g_exit_code = Fail(name, angles.status()));
      events = fixations::Dwell(*angles, *rec).events;
      if (args->head_fixed)
        for (ViewingEvent& ev : events) ev.world_from_head = Rigid3d{};
      if (!rec->samples.time().empty()) start = rec->samples.time().front();
    }
    // The scene, its targets, how it moves, and its ray caster.
    std::optional<scene::Scene> sc;
    std::optional<scene::RayCaster> caster;
    scene::Motion motion;
    gaze::SceneView view;
    if (!args->scene.empty()) {
      progress.Step("loading " + args->scene);
      auto s = scene::LoadScene(args->scene, args->load);
      if (!s.ok()) return void(g_exit_code = Fail(name, s.status()));
      sc = std::move(*s);
      scene::TargetOptions to;
      to.patterns = args->targets;
      auto targets = scene::SelectTargets(*sc, to);
      if (!targets.ok()) return void(g_exit_code = Fail(name, targets.status()));
      PrintSceneWarnings(*sc, *targets);
      motion.animation_start = start + FromSeconds(args->animation_start_s);
      motion.loop = args->loop;
      if (!args->object_poses.empty()) {
        scene::PoseFileOptions object_options;
        object_options.world_from_tracker = args->pose_options.world_from_tracker;
        auto tracks = scene::ReadNodeTracks(*sc, args->object_poses, object_options);
        if (!tracks.ok()) return void(g_exit_code = Fail(name, tracks.status()));
        motion.tracks = std::move(*tracks);
      }
      progress.Step("building the ray caster");
      auto rc = scene::RayCaster::Create(*sc);
      if (!rc.ok()) return void(g_exit_code = Fail(name, rc.status()));
      caster = std::move(*rc);
      view.scene = &*sc;
      view.caster = &*caster;
      view.motion = (!sc->animations.empty() || !motion.tracks.empty()) ? &motion : nullptr;
      if (!args->targets.empty())
        for (int t : targets->target_of_node) view.accept.push_back(t >= 0);
    }
    progress.Step("locating " + std::to_string(events.size()) + " events");
    const gaze::PorSummary sum = gaze::LocateEvents(&events, view.scene ? &view : nullptr, po);
    progress.Step("writing " + args->out);
    if (Status w = WriteEventsTsv(events, start, args->out); !w.ok())
      return void(g_exit_code = Fail(name, w));
    progress.End();
    std::map<std::string, std::size_t> objects;
    for (const ViewingEvent& e : events)
      if (!e.object.empty()) ++objects[e.object];
    if (args->json) {
      const nlohmann::json j = {{"events",
                                 {{"total", sum.events},
                                  {"located", sum.located},
                                  {"on_object", sum.on_object},
                                  {"no_head_pose", sum.no_head_pose},
                                  {"no_hit", sum.no_hit},
                                  {"back_face", sum.back_face},
                                  {"depth_flagged", sum.depth_flagged}}},
                                {"method", args->method},
                                {"objects", objects},
                                {"out", args->out}};
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf(
        "events      %zu located of %zu (%zu on an object; %zu without head pose, %zu rays hit nothing, %zu "
        "met a surface from behind, %zu vergence estimates flagged)\n",
        sum.located, sum.events, sum.on_object, sum.no_head_pose, sum.no_hit, sum.back_face,
        sum.depth_flagged);
    for (const auto& [o, n] : objects) std::printf("object      %-30s %zu\n", o.c_str(), n);
    std::printf("wrote       %s\n", args->out.c_str());
  });
}

void AddCalibrate(CLI::App& app) {
  struct Args {
    ReaderArgs reader;
    std::string targets, out, head_poses, targets_frame = "auto", registration;
    scene::PoseFileOptions pose_options;
    gaze::CalibrationOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("calibrate", "Fit per-eye gaze corrections from calibration targets (Ceres)");
  AddReaderOptions(cmd, &args->reader);
  cmd->add_option("--targets", args->targets,
                  "CSV: name,x,y,z,start_s,end_s[,held_out] (metres, seconds from the start)")
      ->required();
  cmd->add_option("--head-poses", args->head_poses,
                  "world_from_head over time (targets are then in the world frame)");
  AddRegistration(cmd, &args->registration);
  cmd->add_option("--targets-frame", args->targets_frame,
                  "auto (the world's with head poses, else the head's), head or world (needs head poses)")
      ->check(CLI::IsMember({"auto", "head", "world"}))
      ->capture_default_str();
  cmd->add_option("--pupil-marker-size-m", args->pose_options.pupil_marker_size_m,
                  "edge length of Pupil's markers");
  cmd->add_flag("--fit-positions", args->options.fit_positions,
                "also fit eye-position offsets (needs two depths)");
  cmd->add_option("--position-prior-mm", args->options.position_prior_m,
                  "σ of the position prior (given in mm)")
      ->transform([](std::string s) { return std::to_string(std::stod(s) / 1000.0); });
  cmd->add_flag("--fit-depth", args->options.fit_depth,
                "also fit a vergence depth correction (needs three depths)");
  cmd->add_option("--robust-loss-deg", args->options.robust_loss_deg, "Huber loss scale, degrees");
  cmd->add_option("--skip-ms", args->options.skip_ms, "leave out this much of each target span's start");
  cmd->add_option("--out", args->out, "the calibration file to write (JSON)");
  cmd->callback([args] {
    const char* name = "calibrate";
    args->options.targets_frame = args->targets_frame == "head"    ? gaze::TargetsFrame::kHead
                                  : args->targets_frame == "world" ? gaze::TargetsFrame::kWorld
                                                                   : gaze::TargetsFrame::kAuto;
    ProgressLine progress;
    auto rec = args->reader.Read(args->reader.file, &progress);
    if (!rec.ok()) return void(g_exit_code = Fail(name, rec.status()));
    if (Status r = ReadRegistration(args->registration, &args->pose_options); !r.ok())
      return void(g_exit_code = Fail(name, r));
    if (!args->head_poses.empty()) {
      auto h = HeadTrack(args->head_poses, args->pose_options);
      if (!h.ok()) return void(g_exit_code = Fail(name, h.status()));
      rec->head_poses = scene::ToPoseSamples(*h);
    }
    if (rec->samples.time().empty())
      return void(g_exit_code = Fail(name, InvalidArgument(args->reader.file + ": no samples")));
    auto targets = gaze::ReadCalibrationTargets(args->targets, rec->samples.time().front());
    if (!targets.ok()) return void(g_exit_code = Fail(name, targets.status()));
    auto fit = gaze::FitCalibration(*rec, *targets, args->options);
    if (!fit.ok()) return void(g_exit_code = Fail(name, fit.status()));
    std::printf("%s", fit->summary.BriefReport().c_str());
    for (const std::string& w : fit->summary.warnings) std::fprintf(stderr, "regard calibrate: warning: %s\n", w.c_str());
    if (!args->out.empty()) {
      if (Status w = gaze::WriteCalibration(fit->calibration, args->out); !w.ok())
        return void(g_exit_code = Fail(name, w));
      std::printf("wrote       %s\n", args->out.c_str());
    }
  });
}

}  // namespace regard::app
