// A study file (YAML, docs/study-file.md): the scene and its targets, the participants with their
// attributes and recordings, the pipeline's settings, subgroups as filters on attributes, the
// comparisons between subgroups, and where the outputs go. LoadStudy validates all of it before
// anything runs and reports every problem of the file at once, each as
//   study.yaml:12:5: participants[2].recording: no such file: p03/gazedata.gz
// (file, line, column, the key's path, what was expected). Paths in the file are relative to the
// file's folder; the Study holds them resolved.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/fixations/detect.h"
#include "regard/gaze/por.h"
#include "regard/heatmap/bake.h"
#include "regard/heatmap/export.h"
#include "regard/ingest/ingest.h"
#include "regard/studies/filter.h"

namespace regard::studies {

struct Participant {
  std::string id;  // unique in the study; letters, digits, '-', '_', '.'
  Attributes attributes;
  std::string recording;    // the recording file or export folder (resolved)
  std::string format;       // reader name; empty: detected from the file
  std::string head_poses;   // a pose file with the node "head" (resolved); empty with head_fixed
  bool head_fixed = false;  // the head frame is the world frame (VR logs in world, a chin rest)
  std::string calibration;  // per-eye corrections from `regard calibrate` (resolved), optional
  // Or the calibration (and validation) targets looked at during the recording, to fit the
  // corrections here: a targets CSV as `regard calibrate --targets` reads (held-out rows validate).
  std::string calibration_targets;
  // The part of the recording to analyse, seconds from its first sample (the rest, e.g. the
  // calibration, gets no point of regard and no attention); end 0: to the end.
  double analysis_start_s = 0, analysis_end_s = 0;
  double animation_start_s = 0;  // seconds from the recording's first sample to the scene's t = 0
  int line = 0;                  // where the participant starts in the study file (1-based)
};

struct Pipeline {
  // Fixations: a method and/or preset with option overrides ("threshold_deg_s=80").
  std::string fixation_method, fixation_preset = "tobii-glasses";
  std::vector<std::string> fixation_options;
  fixations::DetectorConfig detector;  // what those make
  gaze::PorOptions gaze;               // method hybrid by default in a study (vergence picks the surface)
  heatmap::BakeOptions bake;           // attention model, texture policy, baker and visibility
  heatmap::Backend backend = heatmap::Backend::kCpu;  // which baker: cpu, gl or auto
  heatmap::ColorOptions color;                        // normalization and colour map of the pictures
};

struct Subgroup {
  std::string name;
  Filter filter;
  std::vector<std::size_t> members;  // indices into Study::participants
};

struct Comparison {
  std::size_t a = 0, b = 0;  // indices into Study::subgroups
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
};

// Reads and validates; every error of the file is reported at once, one per line.
Result<Study> LoadStudy(const std::string& path);
// The same from text (tests); `path` names the file in messages and anchors relative paths.
Result<Study> ParseStudy(const std::string& text, const std::string& path);

}  // namespace regard::studies
