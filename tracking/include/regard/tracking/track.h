// The head pose over a whole scene video: every frame's markers and camera pose, the single-marker
// frames' mirror ambiguity resolved by their neighbours in time, and the result as regard's
// head-pose track (so that gaze, bake and run take it as they take motion capture).
//
// Frames are decoded on one thread and searched for markers on the others (`threads`), a few frames
// in flight at a time, so that the video is never held in memory.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "regard/core/recording.h"
#include "regard/core/status.h"
#include "regard/core/time.h"
#include "regard/tracking/camera.h"
#include "regard/tracking/marker_map.h"
#include "regard/tracking/markers.h"
#include "regard/tracking/pose.h"
#include "regard/tracking/scene_video.h"

namespace regard::tracking {

// The smoother over the track (Ceres): every frame with a marker of the map is one pose, fitted at
// once to its corners (a robust loss, so that a misread corner does not pull) and to a
// constant-velocity prior between neighbouring frames — the head's acceleration as a Gaussian of
// `acceleration_m_s2` and `angular_acceleration_deg_s2`. A frame whose single marker left two
// poses, or whose corners fit badly on their own, takes the pose its neighbours agree with; frames
// without markers stay without a pose, and no prior spans more than `max_gap_s`.
struct SmoothOptions {
  bool enabled = true;
  double corner_sigma_px = 0.3;  // a corner's detection noise (pixels)
  double robust_sigmas = 3;      // Huber loss: corners beyond this many sigmas count linearly
  double acceleration_m_s2 = 6;  // head acceleration, one sigma (walking: 2–4 m/s² up and down)
  double angular_acceleration_deg_s2 = 600;  // a 120°/s turn begun over a fifth of a second
  double max_gap_s = 0.25;                   // frames further apart are smoothed separately
  std::size_t window = 600;                  // frames solved at once (consecutive windows share two frames)
  std::string Check() const;                 // "" or "field: rule"
};

struct TrackOptions {
  std::string family = "apriltag36h11";  // the printed markers' family (markers.h)
  DetectOptions detect;
  PoseOptions pose;
  // An ambiguous frame takes the candidate pose whose rotation is nearest that of the nearest ok
  // frame within `ambiguity_window_s`, where it is nearer by `ambiguity_margin_deg` or more than the
  // other candidate; otherwise it stays ambiguous (and has no head pose).
  double ambiguity_window_s = 0.5;
  double ambiguity_margin_deg = 5.0;
  SmoothOptions smooth;
  int threads = 0;            // marker searches at once (0: one per core less the decoder's)
  std::string Check() const;  // "" or "field: rule"
};

struct TrackedFrame {
  std::size_t index = 0;  // in the video
  Timestamp time = 0;     // on the recording's clock
  FramePose pose;         // world_from_camera and its figures (pose.h); smoothed where smoothing ran
  Rigid3d single;         // the frame's pose from its own corners alone (before smoothing)
  int seen = 0;           // markers of the family found in the frame (in the map or not)
  bool resolved = false;  // an ambiguous single-marker pose chosen by its neighbours
  bool smoothed = false;  // the pose is the smoother's
  std::vector<MarkerSighting> sightings;  // the map's markers found (for the smoother and overlays)
};

struct TrackStats {
  std::size_t frames = 0, ok = 0, resolved = 0, ambiguous = 0, rejected = 0, no_markers = 0, smoothed = 0;
  // Seconds spent, summed over threads: decoding (and the grey conversion), marker search, pose;
  // and the smoother's.
  double decode_s = 0, detect_s = 0, pose_s = 0, smooth_s = 0;
};

// Progress: frames done so far and the video's frame count (0 where unknown).
using TrackProgress = std::function<void(std::size_t done, std::size_t total)>;

// Every frame of `video`, in order. Errors: the video's (a frame that cannot be decoded, more frames
// than times), bad options, or a camera whose image size is not the video's.
Result<std::vector<TrackedFrame>> TrackMarkers(SceneVideoReader& video, const MarkerMap& map,
                                               const CameraIntrinsics& camera,
                                               const TrackOptions& options = {}, TrackStats* stats = nullptr,
                                               const TrackProgress& progress = {});

// Ambiguous frames resolved by the nearest ok frame in time (TrackOptions' rule); returns how many.
std::size_t ResolveAmbiguities(std::vector<TrackedFrame>* frames, const TrackOptions& options);

// The smoother (SmoothOptions) over `frames`, in place; returns how many frames it posed. Frames of
// statuses ok, ambiguous and rejected with a marker of the map take part; each comes out ok or
// rejected by `pose.max_rms_px` on its smoothed pose.
Result<std::size_t> SmoothTrack(std::vector<TrackedFrame>* frames, const MarkerMap& map,
                                const CameraIntrinsics& camera, const TrackOptions& options);

// The ok frames as the recording's head poses: world_from_head = world_from_camera · camera_from_head
// (camera.h's HeadFromCamera), at the frames' times.
std::vector<PoseSample> HeadPoses(const std::vector<TrackedFrame>& frames);

// A video for checking the track by eye: each frame of `video` with the markers found (green
// outlines, their ids) and the map's corners reprojected through the frame's pose (red crosses;
// on a good pose they sit on the green corners), and a line of the frame's status, markers and RMS.
// The file's extension picks the codec as WriteMarkerVideo's (synth.h): .mkv, .mp4 or .avi.
Status WriteOverlayVideo(const SceneVideo& video, const std::vector<TrackedFrame>& frames, const MarkerMap& map,
                         const std::string& family, const CameraIntrinsics& camera, const std::string& path);

// The ok frames' head poses as a pose file (scene/poses.h: `time_ns,node,px,py,pz,qx,qy,qz,qw`,
// the node "head"), which `regard gaze --head-poses` and a study's head_poses read.
std::string HeadPoseFileText(const std::vector<TrackedFrame>& frames);

// Every frame's figures as CSV: frame, time_ns, status, markers (of the map used), seen (of the
// family found), rms_px, smoothed, resolved, and the head pose (px..qw; empty where there is none).
std::string FramesCsvText(const std::vector<TrackedFrame>& frames);

}  // namespace regard::tracking
