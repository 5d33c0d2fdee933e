// Running a study: per participant ingest → fixations → 3D points of regard → Attention Textures,
// then the subgroups' sums, their comparisons, tables and reports — `regard run`.
//
// Layout of the output folder:
//   participants/<id>/  events.tsv, events.json, quality.json (stage 1: the recording and its
//                       fixations), por.tsv (stage 2: where each landed), attention/<target>.exr,
//                       .png (stage 3: the attended targets), participant.json, report.html
//   subgroups/<name>/   <target>.exr (the members' sum), .png (the mean per member, one colour
//                       scale over all subgroups), scene_attention.glb
//   comparisons/<a>-vs-<b>/  <target>.diff.exr (mean a − mean b), report.html
//   tables/             participants.csv, objects.csv, subgroup_objects.csv, similarity.csv
//   index.html, run.json
// Each stage of a participant is skipped when its key (a hash of its inputs' bytes and every
// setting it depends on, with the stage before's key) matches the one stored beside its outputs,
// so a second run does nothing and a changed setting reruns only what depends on it. Every file
// is written to a temporary name and renamed, and a stage's key only after its files, so an
// interrupted run leaves earlier outputs valid and the next run resumes. A participant whose
// recording is broken is reported and left out of the sums; the others go on (unless strict).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/studies/study.h"

namespace regard::studies {

struct RunOptions {
  std::string out;      // the output folder; empty: the study's
  int jobs = 0;         // participants side by side; 0: one per core
  bool strict = false;  // stop at the first participant that fails (and fail the run)
  // Called after each stage of each participant (one call at a time, from any thread): the stage
  // ("events", "gaze", "bake", "report"), the participant, how many of `total` participant stages
  // are done, and whether the stage was taken from the cache; then after each of the summary's
  // steps ("subgroups", "comparisons"), with the subgroup or comparison and how many of that
  // step's `total` are done.
  std::function<void(const std::string& stage, const std::string& participant, std::size_t done,
                     std::size_t total, bool cached)>
      progress;
};

struct ParticipantOutcome {
  std::string id;
  Status status;  // ok, or the failed stage and why
  std::size_t samples = 0, fixations = 0, located = 0, on_object = 0;
  std::size_t back_face = 0;  // fixations whose ray met a one-sided surface from behind (not placed)
  double duration_s = 0;
  bool events_cached = false, gaze_cached = false, bake_cached = false;
  // With head_poses from markers: the scene video's frames, those with a head pose, and whether
  // the tracking stage was unchanged (true where there is none).
  std::size_t video_frames = 0, posed_frames = 0;
  bool markers_cached = true;
};

struct RunSummary {
  std::string out;
  std::string study_hash;  // XXH3 of the study file's bytes
  std::vector<ParticipantOutcome> participants;
  std::size_t failed = 0;
  bool summary_cached = false;  // subgroups, comparisons, tables and reports unchanged
  std::string BriefReport() const;
};

Result<RunSummary> RunStudy(const Study& study, const RunOptions& options = {});

}  // namespace regard::studies
