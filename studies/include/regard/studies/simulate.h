// A study simulator with planted truth: participants in groups walk along a shelf scene (from
// `regard synth-scene`) and look at its products, each group preferring one kind of product, with
// realistic noise, blinks and data loss. Each participant's recording is written as a Tobii Pro
// Glasses 3 gazedata.gz (eye-in-head gaze) with a head-pose file beside it, and a study file ties
// them together — the input of `regard run`, deterministic from a seed.
//
// The wearer: the head 0.9–1.4 m in front of the shelf, drifting along it over the recording,
// turning about halfway toward each new target (the eyes do the rest); fixations of 180–600 ms on
// a point of a product that the head's eye line reaches unoccluded, main-sequence saccades between
// them, white angular noise per eye, a blink every 2–6 s, and short losses of one eye.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "regard/core/status.h"

namespace regard::studies {

struct SimulatedGroup {
  std::string name;            // the participants' "group" attribute
  std::string preferred_kind;  // product kind (the last part of its node name: can, cereal, ...)
  double preference = 4.0;     // how much likelier a product of that kind is chosen than another
  int participants = 3;
};

// A condition of a within-subject design: with its own preferred kind, every participant prefers
// that kind in it instead of its group's (a planted within-subject effect); without, the group's.
struct SimulatedCondition {
  std::string name;
  std::string preferred_kind;
  double preference = 4.0;
};

struct StudySimulationOptions {
  std::uint32_t seed = 1;
  std::vector<SimulatedGroup> groups = {{"expert", "can", 4.0, 3}, {"novice", "cereal", 4.0, 3}};
  double duration_s = 30.0;  // the walk along the shelf (after the calibration, if any)
  double rate_hz = 100.0;    // Tobii Pro Glasses 3
  double noise_deg = 0.25;   // per axis, per eye
  double loss_share = 0.02;  // share of samples lost on one eye (short bursts)
  // The tracker's error: each eye's recorded ray is turned by this much in yaw (opposite ways for
  // the two eyes) and half of it in pitch. With `calibrate`, each recording starts with an 11.75 s
  // calibration (9 targets 1 m ahead on a ±12° grid, 2 held out for validation, 0.8 s each) written
  // as calibration_targets.csv, and the study file fits it and analyses only what follows.
  double tracker_error_deg = 1.0;
  bool calibrate = true;
  std::string node_prefix = "product_";
  // Conditions: each walk is cut into trials of trial_s that take the conditions in turn (A, B, A,
  // B, ...), written as <dir>/trials.csv; the study file reads it (defaults.trials) and compares
  // the first two conditions within participants.
  std::vector<SimulatedCondition> conditions;
  double trial_s = 5.0;
  std::string Check() const;  // "" or "field: rule"
};

struct SimulatedParticipant {
  std::string id, group;
  int age = 0;
  std::size_t fixations = 0;              // on products (after the calibration)
  double calibration_s = 0;               // the calibration's length at the start of the recording
  std::map<std::string, double> dwell_s;  // planted fixation time per product node
};

struct SimulatedStudy {
  std::string study_file;
  std::vector<SimulatedParticipant> participants;
};

// Writes <dir>/<id>/gazedata.gz and <dir>/<id>/head_poses.csv for each participant and
// <dir>/study.yaml (scene given relative to it; subgroups per group and their comparison).
Result<SimulatedStudy> SimulateStudy(const std::string& scene_path, const std::string& dir,
                                     const StudySimulationOptions& options);

}  // namespace regard::studies
