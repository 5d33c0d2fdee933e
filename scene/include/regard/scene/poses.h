// Pose files: where tracked things were over time — objects picked up and moved during a study,
// tracked real objects, or the wearer's head (motion capture, a VR tracking log, Pupil's head pose
// tracker) for mobile eye trackers, which know only eye-in-head gaze.
//
// Formats (chosen by the file's header or first character):
//  - CSV with the header `time_s,node,px,py,pz,qx,qy,qz,qw` (or `time_ns,...`): seconds (or
//    nanoseconds) on the gaze recording's clock, the node's name, world position in metres and
//    orientation as a unit quaternion (x, y, z, w);
//  - JSON: an array of {"time_s": t, "node": name, "position": [x, y, z], "rotation": [x, y, z, w]};
//  - Pupil Player's head_pose_tracker_poses.csv (`timestamp,rotation_x,...,translation_z,...`): the
//    scene camera's pose in the marker model (Rodrigues vector, translation in marker-size units),
//    taken as the node "head"; the model's frame is taken as the world frame, its unit scaled by
//    `pupil_marker_size_m`, and the OpenCV camera axes turned into regard's head frame
//    (x right, y up, -z forward).
// Times are aligned to the gaze clock as t_gaze = t_file · (1 + drift_ppm · 1e-6) + offset.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/recording.h"
#include "regard/core/status.h"
#include "regard/core/time.h"
#include "regard/scene/registration.h"
#include "regard/scene/state.h"

namespace regard::scene {

struct PoseFileOptions {
  double offset_ms = 0;            // added to every time after the drift
  double drift_ppm = 0;            // clock-rate difference of the pose source, parts per million
  double pupil_marker_size_m = 0;  // Pupil head-pose exports: the markers' edge length (required there)
  // The poses are in a tracker's frame: each becomes world_from_tracker · pose (regard register).
  std::optional<WorldFromTracker> world_from_tracker;
  std::string Check() const;
};

struct TimedPoses {
  std::vector<Timestamp> time;           // increasing
  std::vector<Rigid3d> world_from_node;  // one per time
};

// Poses by node name. Errors name the file, the line (or JSON element) and what was expected:
// a missing column, a non-number, a quaternion of zero length, times that go backward for a node.
Result<std::map<std::string, TimedPoses>> ReadPoseFile(const std::string& path,
                                                       const PoseFileOptions& options);

// The tracks of a pose file for the scene's nodes (by name); a node the scene does not have is an
// error naming it.
Result<std::vector<PoseTrack>> ReadNodeTracks(const Scene& scene, const std::string& path,
                                              const PoseFileOptions& options = {});

// A track as the recording's head poses (world_from_head samples).
std::vector<PoseSample> ToPoseSamples(const TimedPoses& poses);

}  // namespace regard::scene
