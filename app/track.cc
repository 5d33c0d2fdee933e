// regard track-markers: a mobile eye tracker's head pose from the printed markers its scene camera
// saw — every frame's markers and pose, smoothed over the track — written as the pose file that
// `regard gaze --head-poses` reads, and a CSV of every frame's figures.
#include "regard/tracking/track.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "progress.h"
#include "regard/core/files.h"
#include "regard/scene/scene.h"
#include "regard/tracking/calibrate.h"
#include "regard/tracking/map_builder.h"

namespace regard::app {
namespace {

struct TrackArgs {
  std::string recording, scene, markers, intrinsics, out, overlay;
  scene::LoadOptions load;
  tracking::TrackOptions options;
  bool no_smooth = false, json = false;
};

// The marker map: the file's where one is given, else the scene's marker_<family>_<id> nodes.
Result<tracking::MarkerMap> MapOf(const TrackArgs& a) {
  if (!a.markers.empty()) return tracking::ReadMarkerMap(a.markers);
  if (a.scene.empty())
    return InvalidArgument("give --scene (its marker_<family>_<id> nodes) or --markers (a marker map file)");
  REGARD_ASSIGN_OR_RETURN(const scene::Scene s, scene::LoadScene(a.scene, a.load));
  REGARD_ASSIGN_OR_RETURN(tracking::MarkerMap map, tracking::MarkerMapFromScene(s));
  if (map.markers.empty())
    return InvalidArgument(a.scene + ": no node named marker_<family>_<id> (e.g. marker_apriltag36h11_0)");
  return map;
}

void PrintSummary(const TrackArgs& a, const tracking::SceneVideo& video, const tracking::TrackStats& s,
                  double seconds) {
  const auto pct = [&](std::size_t n) {
    return s.frames ? 100.0 * static_cast<double>(n) / static_cast<double>(s.frames) : 0.0;
  };
  std::printf("video       %s (%s), %zu frames\n", video.video.string().c_str(),
              tracking::ToString(video.layout), s.frames);
  std::printf(
      "poses       %zu ok (%.1f%%; %zu smoothed, %zu single-marker ambiguities resolved), %zu ambiguous, "
      "%zu rejected, %zu without markers\n",
      s.ok, pct(s.ok), s.smoothed, s.resolved, s.ambiguous, s.rejected, s.no_markers);
  const double work = s.decode_s + s.detect_s + s.pose_s + s.smooth_s;
  const auto share = [&](double x) { return work > 0 ? 100 * x / work : 0.0; };
  std::printf(
      "speed       %.1f frames/s (%.1f s): decoding %.0f%%, markers %.0f%%, pose %.0f%%, smoother %.0f%% of "
      "the "
      "work\n",
      seconds > 0 ? static_cast<double>(s.frames) / seconds : 0.0, seconds, share(s.decode_s),
      share(s.detect_s), share(s.pose_s), share(s.smooth_s));
  std::printf("wrote       %s/head_poses.csv, %s/frames.csv\n", a.out.c_str(), a.out.c_str());
}

Status Track(TrackArgs& a) {
  a.options.smooth.enabled = !a.no_smooth;
  REGARD_ASSIGN_OR_RETURN(const tracking::SceneVideo video, tracking::FindSceneVideo(a.recording));
  if (a.intrinsics.empty() && video.intrinsics_file.empty())
    return InvalidArgument("give --intrinsics (the recording carries no world.intrinsics or recording.g3)");
  REGARD_ASSIGN_OR_RETURN(
      const tracking::CameraIntrinsics camera,
      tracking::ReadCameraIntrinsics(a.intrinsics.empty() ? video.intrinsics_file : a.intrinsics));
  REGARD_ASSIGN_OR_RETURN(const tracking::MarkerMap map, MapOf(a));
  REGARD_ASSIGN_OR_RETURN(tracking::SceneVideoReader reader, tracking::SceneVideoReader::Open(video));
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) return IoError(a.out + ": cannot create the folder: " + ec.message());
  tracking::TrackStats stats;
  const auto start = std::chrono::steady_clock::now();
  std::vector<tracking::TrackedFrame> frames;
  {
    ProgressLine progress;
    progress.Step("tracking markers in " + video.video.filename().string(), reader.frame_count());
    REGARD_ASSIGN_OR_RETURN(frames, tracking::TrackMarkers(reader, map, camera, a.options, &stats,
                                                           [&](std::size_t done, std::size_t total) {
                                                             progress.Set(done, total);
                                                           }));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::filesystem::path out(a.out);
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(out / "head_poses.csv", tracking::HeadPoseFileText(frames)));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(out / "frames.csv", tracking::FramesCsvText(frames)));
  if (!a.overlay.empty()) {
    ProgressLine progress;
    progress.Step("writing the overlay " + a.overlay);
    REGARD_RETURN_IF_ERROR(
        tracking::WriteOverlayVideo(video, frames, map, a.options.family, camera, a.overlay));
  }
  if (a.json) {
    const nlohmann::json j = {{"video", video.video.string()},
                              {"layout", tracking::ToString(video.layout)},
                              {"frames", stats.frames},
                              {"ok", stats.ok},
                              {"smoothed", stats.smoothed},
                              {"resolved", stats.resolved},
                              {"ambiguous", stats.ambiguous},
                              {"rejected", stats.rejected},
                              {"no_markers", stats.no_markers},
                              {"seconds", seconds},
                              {"head_poses", (out / "head_poses.csv").string()},
                              {"frames_csv", (out / "frames.csv").string()}};
    std::cout << j.dump(2) << "\n";
  } else {
    PrintSummary(a, video, stats, seconds);
  }
  if (stats.ok == 0)
    std::fprintf(stderr,
                 "regard track-markers: warning: no frame has a pose (are --intrinsics, the family and the "
                 "marker map those of this recording?)\n");
  return OkStatus();
}

}  // namespace

void AddTrackMarkers(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd = app.add_subcommand(
      "track-markers",
      "The head pose of a mobile eye tracker from the printed markers its scene camera saw (the pose file "
      "regard gaze reads as its head poses)");
  cmd->add_option(
         "RECORDING", args->recording,
         "the recording folder (Pupil Core, Invisible, Neon, a Pupil Cloud export, Tobii Glasses 2 or 3) "
         "or its scene video")
      ->required();
  cmd->add_option("--scene", args->scene,
                  "the room's glTF, whose marker_<family>_<id> nodes are the markers");
  cmd->add_option("--markers", args->markers, "a marker map file (YAML) instead of the scene's nodes");
  AddResourceFolders(cmd, &args->load);
  cmd->add_option(
      "--intrinsics", args->intrinsics,
      "the scene camera's intrinsics: regard's YAML, Pupil's world.intrinsics or a Tobii Glasses 3 "
      "recording.g3 (default: the recording's own, where it has one)");
  cmd->add_option("--out", args->out, "the folder for head_poses.csv and frames.csv")->required();
  cmd->add_option("--family", args->options.family, "the markers' family (e.g. apriltag36h11, aruco4x4_50)")
      ->capture_default_str();
  cmd->add_option("--max-rms-px", args->options.pose.max_rms_px,
                  "a pose whose corners fit worse than this (pixels RMS) is rejected")
      ->capture_default_str();
  cmd->add_option(
      "--overlay", args->overlay,
      "also write the video with the markers found (green), the map's corners reprojected through each "
      "pose (red) and each frame's status, for checking by eye (.mkv, .mp4 or .avi)");
  cmd->add_flag("--no-smooth", args->no_smooth, "each frame's own pose, without the smoother over the track");
  cmd->add_option("--acceleration", args->options.smooth.acceleration_m_s2,
                  "the smoother's head acceleration, one sigma (m/s²)")
      ->capture_default_str();
  cmd->add_option("--angular-acceleration", args->options.smooth.angular_acceleration_deg_s2,
                  "the smoother's head angular acceleration, one sigma (°/s²)")
      ->capture_default_str();
  cmd->add_option("--threads", args->options.threads, "marker searches at once (0: one per core)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print the summary as JSON");
  cmd->callback([args] {
    if (Status s = Track(*args); !s.ok()) g_exit_code = Fail("track-markers", s);
  });
}

void AddMapMarkers(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  auto build = std::make_shared<tracking::MapBuildOptions>();
  CLI::App* cmd = app.add_subcommand("map-markers",
                                     "A marker map from a scene video: the markers nobody measured placed by "
                                     "a bundle adjustment against three "
                                     "or more known ones (the markers file of track-markers)");
  cmd->add_option("RECORDING", args->recording, "the recording folder or its scene video")->required();
  cmd->add_option("--scene", args->scene,
                  "the room's glTF, whose marker_<family>_<id> nodes are the known markers");
  cmd->add_option("--markers", args->markers, "the known markers as a marker map file instead");
  AddResourceFolders(cmd, &args->load);
  cmd->add_option("--intrinsics", args->intrinsics,
                  "the scene camera's intrinsics (default: the recording's own, where it has one)");
  cmd->add_option("--family", build->family, "the markers' family")->capture_default_str();
  cmd->add_option("--side-m", build->side_m, "the printed side of the new markers, metres")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "the marker map to write (YAML: the known markers and the new ones)")
      ->required();
  cmd->callback([args, build] {
    auto fail = [](const Status& s) { g_exit_code = Fail("map-markers", s); };
    auto video = tracking::FindSceneVideo(args->recording);
    if (!video.ok()) return fail(video.status());
    if (args->intrinsics.empty() && video->intrinsics_file.empty())
      return fail(
          InvalidArgument("give --intrinsics (the recording carries no world.intrinsics or recording.g3)"));
    auto camera =
        tracking::ReadCameraIntrinsics(args->intrinsics.empty() ? video->intrinsics_file : args->intrinsics);
    if (!camera.ok()) return fail(camera.status());
    auto known = MapOf(*args);
    if (!known.ok()) return fail(known.status());
    auto reader = tracking::SceneVideoReader::Open(*video);
    if (!reader.ok()) return fail(reader.status());
    tracking::MapBuildStats st;
    Result<tracking::MarkerMap> map = [&] {
      ProgressLine progress;
      progress.Step("mapping the markers of " + video->video.filename().string());
      return tracking::BuildMarkerMap(*reader, *known, *camera, *build, &st);
    }();
    if (!map.ok()) return fail(map.status());
    if (Status s = WriteFileAtomically(args->out, tracking::MarkerMapYaml(*map)); !s.ok()) return fail(s);
    const auto ids = [](const std::vector<int>& v) {
      std::string out;
      for (int id : v) out += (out.empty() ? "" : " ") + std::to_string(id);
      return out.empty() ? std::string("none") : out;
    };
    std::printf("video       %zu frames; %zu known markers seen\n", st.frames, st.known_seen);
    std::printf("placed      %zu new markers (%s), %zu frames adjusted, %.3f px RMS\n", st.placed.size(),
                ids(st.placed).c_str(), st.adjusted_frames, st.rms_px);
    if (!st.left_out.empty())
      std::printf("left out    %s (seen in too few frames whose camera the placed markers pose)\n",
                  ids(st.left_out).c_str());
    std::printf("wrote       %s\n", args->out.c_str());
  });
}

void AddCalibrateCamera(CLI::App& app) {
  struct Args {
    std::string video, out, model = "radial-tangential";
    std::vector<int> squares{7, 5};
    tracking::CameraCalibrationOptions options;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("calibrate-camera",
                                     "A scene camera's intrinsics from a video of a printed ChArUco board "
                                     "(the --intrinsics of track-markers)");
  cmd->add_option("VIDEO", args->video, "the video of the board (or the recording folder holding it)")
      ->required();
  cmd->add_option("--out", args->out, "the intrinsics file to write (YAML)")->required();
  cmd->add_option("--squares", args->squares, "the board's squares across and down")
      ->expected(2)
      ->capture_default_str();
  cmd->add_option("--square-m", args->options.board.square_m, "a square's side as printed, metres")
      ->capture_default_str();
  cmd->add_option("--marker-m", args->options.board.marker_m, "a marker's side as printed, metres")
      ->capture_default_str();
  cmd->add_option("--family", args->options.board.family, "the board's marker family")->capture_default_str();
  cmd->add_option("--model", args->model, "the lens model: radial-tangential or fisheye")
      ->check(CLI::IsMember({"radial-tangential", "fisheye"}))
      ->capture_default_str();
  cmd->add_option("--max-views", args->options.max_views, "views used at most, spread over the video")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print the summary as JSON");
  cmd->callback([args] {
    auto fail = [](const Status& s) { g_exit_code = Fail("calibrate-camera", s); };
    tracking::CameraCalibrationOptions& o = args->options;
    o.board.squares_x = args->squares[0], o.board.squares_y = args->squares[1];
    o.model =
        args->model == "fisheye" ? tracking::LensModel::kFisheye : tracking::LensModel::kRadialTangential;
    auto video = tracking::FindSceneVideo(args->video);
    if (!video.ok()) return fail(video.status());
    auto reader = tracking::SceneVideoReader::Open(*video);
    if (!reader.ok()) return fail(reader.status());
    Result<tracking::CameraCalibration> cal = [&] {
      ProgressLine progress;
      progress.Step("finding the board in " + video->video.filename().string(), reader->frame_count());
      return tracking::CalibrateCamera(
          *reader, o, [&](std::size_t done, std::size_t total) { progress.Set(done, total); });
    }();
    if (!cal.ok()) return fail(cal.status());
    if (Status s = WriteFileAtomically(args->out, tracking::CameraIntrinsicsYaml(cal->camera)); !s.ok())
      return fail(s);
    const tracking::CameraIntrinsics& c = cal->camera;
    if (args->json) {
      std::cout << nlohmann::json{{"out", args->out},
                                  {"frames", cal->frames},
                                  {"found", cal->found},
                                  {"views", cal->views},
                                  {"rms_px", cal->rms_px},
                                  {"tilt_spread_deg", cal->tilt_spread_deg},
                                  {"fx", c.fx},
                                  {"fy", c.fy},
                                  {"cx", c.cx},
                                  {"cy", c.cy},
                                  {"distortion", c.distortion}}
                       .dump(2)
                << "\n";
      return;
    }
    std::printf("board       found in %zu of %zu frames; %zu views used, tilted %.0f° apart at most\n",
                cal->found, cal->frames, cal->views, cal->tilt_spread_deg);
    std::printf("camera      %d x %d, fx %.2f, fy %.2f, cx %.2f, cy %.2f (%s)\n", c.width, c.height, c.fx,
                c.fy, c.cx, c.cy, tracking::ToString(c.model));
    std::printf("fit         %.3f px RMS reprojection%s\n", cal->rms_px,
                cal->rms_px > 1 ? " (above 1 px: a blurred or bent board, or the wrong lens model?)" : "");
    std::printf("wrote       %s\n", args->out.c_str());
  });
}

}  // namespace regard::app
