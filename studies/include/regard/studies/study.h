// A study file (YAML, docs/study-file.md): the scene and its targets, the participants with their
// attributes and recordings, the pipeline's settings, subgroups as filters on attributes, the
// comparisons between subgroups, and where the outputs go. LoadStudy validates all of it before
// anything runs and reports every problem of the file at once, each as
//   study.yaml:12:5: participants[2].recording: no such file: p03/gazedata.gz
// (file, line, column, the key's path, what was expected). Paths in the file are relative to the
// file's folder; the Study holds them resolved.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/fixations/detect.h"
#include "regard/gaze/calibration.h"
#include "regard/gaze/por.h"
#include "regard/heatmap/bake.h"
#include "regard/heatmap/export.h"
#include "regard/heatmap/render.h"
#include "regard/ingest/ingest.h"
#include "regard/scene/poses.h"
#include "regard/studies/filter.h"
#include "regard/studies/trials.h"
#include "regard/tracking/track.h"

namespace regard::studies {

struct Pipeline {
  // Fixations: a method and/or preset with option overrides ("threshold_deg_s=80"), the frame the
  // angles are measured in ("" automatic: world with head poses; "head", "world"), which eyes
  // ("mean", "left", "right", "combined") and whether the vendor's blink events count as blinks.
  std::string fixation_method, fixation_preset = "tobii-glasses";
  std::vector<std::string> fixation_options;
  std::string fixation_frame, fixation_eyes = "mean";
  bool vendor_blinks = true;
  fixations::DetectorConfig detector;  // what those make
  gaze::PorOptions gaze;               // method raycast by default in a study
  // How calibration_targets are fitted (pipeline.calibration; regard calibrate's options).
  gaze::CalibrationOptions calibration;
  heatmap::BakeOptions bake;  // attention model, texture policy, baker, visibility, memory limit
  heatmap::Backend backend = heatmap::Backend::kCpu;  // which baker: cpu, gl or auto
  heatmap::ColorOptions color;                        // normalization and colour map of the pictures
};

// Head poses tracked from the printed markers the recording's scene camera saw (a participant's
// `head_poses: {from: markers, ...}`): regard track-markers' work as a stage of the run, cached.
struct MarkerHeadPoses {
  std::string video;       // the scene video or recording folder (resolved); default: the recording
  std::string intrinsics;  // the scene camera's intrinsics (tracking/camera.h; resolved); default: the recording's
  std::string markers;     // a marker map file (resolved); empty: the scene's marker_<family>_<id> nodes
  tracking::TrackOptions options;  // family, max_rms_px, smoothing and its accelerations
};

struct Participant {
  std::string id;  // unique in the study; letters, digits, '-', '_', '.'
  Attributes attributes;
  std::string recording;  // the recording file or export folder (resolved)
  // How the recording is read: format (empty: detected), mapping_file (resolved), screen,
  // min_confidence and the malformed-row and timestamp policies.
  ingest::IngestOptions reading;
  std::string head_poses;  // a pose file with the node "head" (resolved); empty with head_fixed
  std::optional<MarkerHeadPoses> head_from_markers;  // or tracked from the scene video's markers
  bool head_fixed = false;  // the head frame is the world frame (VR logs in world, a chin rest)
  // The head pose file's clock (offset_ms, drift_ppm) and Pupil marker size; the study's
  // registration is added by the run.
  scene::PoseFileOptions head_pose_options;
  std::string object_poses;  // tracked poses of scene nodes during this recording (resolved), optional
  std::string calibration;   // per-eye corrections from `regard calibrate` (resolved), optional
  // Or the calibration (and validation) targets looked at during the recording, to fit the
  // corrections here: a targets CSV as `regard calibrate --targets` reads (held-out rows validate).
  std::string calibration_targets;
  // The part of the recording to analyse, seconds from its first sample (the rest, e.g. the
  // calibration, gets no point of regard and no attention); end 0: to the end.
  double analysis_start_s = 0, analysis_end_s = 0;
  double animation_start_s = 0;  // seconds from the recording's first sample to the scene's t = 0
  // Its recording's trials and their conditions (participants[].trials); none: one analysed part.
  TrialSource trials;
  // Where the participant gives a pipeline of its own (participants[].pipeline): the study's as read,
  // with its overrides of fixations, gaze and calibration; attention, textures, baker and colors are
  // always the study's. Unset: the study's (PipelineOf), so that a change to Study::pipeline after
  // reading reaches every participant without overrides.
  std::optional<Pipeline> pipeline;
  int line = 0;  // where the participant starts in the study file (1-based)
};

struct Subgroup {
  std::string name;
  Filter filter;
  std::vector<std::size_t> members;  // indices into Study::participants
};

// Between two subgroups (a, b), or, with conditions, within subgroup a: each of its participants
// with trials in both conditions, its attention in condition_a against its own in condition_b.
struct Comparison {
  std::size_t a = 0, b = 0;              // indices into Study::subgroups (b unused within)
  std::string condition_a, condition_b;  // both set: within-subject
  bool within() const { return !condition_a.empty(); }
};

struct Study {
  std::string path;  // the study file
  std::string dir;   // its folder: what relative paths are relative to
  std::string name;
  std::string scene;                 // resolved
  std::vector<std::string> targets;  // node name patterns (glob); empty: every node with UVs
  // Folders (resolved) where the scene's external buffers and images may also lie, besides its own
  // (scene.resources; scene::LoadOptions::resource_folders).
  std::vector<std::string> scene_resources;
  // The participants' head poses are in a tracker's frame: its transform into the scene's (resolved;
  // scene.registration, from regard register); "" where they are in the scene's frame already.
  std::string registration;
  bool loop_animations = false;
  bool share_instances = false;  // nodes showing the same mesh share one texture (scene.share_instances)
  std::vector<Participant> participants;
  Pipeline pipeline;
  std::vector<Subgroup> subgroups;  // in file order; "all" (everyone) first unless the file names one
  std::vector<Comparison> comparisons;
  int permutations = 1000;  // permutation test over viewers
  std::uint32_t seed = 1;
  std::string out;  // the output folder (resolved); default <dir>/<name>-results
  // Reviewer renders of every subgroup, comparison and participant (where OpenGL is available):
  // the scene and the `render_targets` most attended targets, the same cameras for every map.
  bool renders = true;
  int render_width = 960, render_height = 600, render_targets = 3;
  // The scene under the renders' heat maps: grey (default) or in its own colours.
  heatmap::SceneColors render_scene_colors = heatmap::SceneColors::kGrey;
  // Each participant's Attention Textures per trial too (participants/<id>/attention/trials/<trial>/).
  bool trial_textures = false;
};

// The pipeline participant `p` of `study` is run with: its own, or the study's.
const Pipeline& PipelineOf(const Study& study, const Participant& p);

// What participant i's stages depend on besides the recording's and the scene's bytes: each
// stage's settings as text and the input files by role ("head_poses=/data/p01/head.csv"; the run
// hashes their bytes, not their paths). regard run's cache keys are made of these, so a setting
// missing here would leave stale results behind when it changes.
struct StageSettings {
  std::string markers, events, gaze, bake, summary;  // markers: "" without head_poses from markers
  std::vector<std::string> markers_files, events_files, gaze_files;
};
StageSettings SettingsOf(const Study& study, std::size_t participant);

// Reads and validates; every error of the file is reported at once, one per line.
Result<Study> LoadStudy(const std::string& path);
// The same from text (tests); `path` names the file in messages and anchors relative paths.
Result<Study> ParseStudy(const std::string& text, const std::string& path);

}  // namespace regard::studies
