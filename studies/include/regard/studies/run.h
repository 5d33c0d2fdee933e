// Running a study: per participant ingest → fixations → 3D points of regard → Attention Textures,
// then the subgroups' sums, their comparisons, tables and reports — `regard run`.
//
// Layout of the output folder:
//   participants/<id>/  events.tsv, events.json, quality.json (stage 1: the recording and its
//                       fixations), por.tsv (stage 2: where each landed), attention/<target>.exr,
//                       .png (stage 3: the attended targets), participant.json, report.html,
//                       scene_attention.glb, renders/ (stage 4: its report)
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
  std::string out;  // the output folder; empty: the study's
  int jobs = 0;     // participants side by side; 0: one per core
  // Threads of each participant's bake; 0: the cores shared among the participants side by side
  // (cores / min(jobs, participants)). Textures are the same to the last bit for the same count on
  // any machine (and agree to round-off across counts): a cluster's jobs give the one they share.
  int bake_jobs = 0;
  bool strict = false;  // stop at the first participant that fails (and fail the run)
  // Called after each stage of each participant (one call at a time, from any thread): the stage
  // ("events", "gaze", "bake", "report"), the participant, how many of `total` participant stages
  // are done, and whether the stage was taken from the cache; then after each of the summary's
  // steps ("subgroups", "comparisons"), with the subgroup or comparison and how many of that
  // step's `total` are done.
  std::function<void(const std::string& stage, const std::string& participant, std::size_t done,
                     std::size_t total, bool cached)>
      progress;

  // A stage run (one cluster job, `regard run STUDY --participant ID --stage S`): only these
  // participants (by id), each under a lock of its own folder so that jobs for different
  // participants run side by side on one results folder; their stages up to and including `stage`
  // ("events" — with the head poses from markers where the study tracks them —, "gaze", "bake" or
  // "report"; empty: all), earlier stages reused where their records hold and run where not; no summary.
  // Each stage reached leaves participants/<id>/<stage>.outcome.json, ok or the failure, as every
  // run does; a participant's failure is recorded there, not returned (unless `strict`).
  std::vector<std::string> participants;
  std::string stage;
  // The summary alone (`--summary-only`): no stage runs. A participant whose records all hold is
  // read back; one whose report.outcome.json records a failure is failed with it, as the run that
  // failed it said; one with neither is failed as not run. Then subgroups, comparisons, tables,
  // the index and the viewer, as a whole run makes them.
  bool summary_only = false;
};

// The stages a participant goes through, in order ("markers" runs within "events").
inline constexpr const char* kParticipantStages[] = {"events", "gaze", "bake", "report"};

struct ParticipantOutcome {
  std::string id;
  Status status;  // ok, or the failed stage and why
  std::size_t samples = 0, fixations = 0, located = 0, on_object = 0;
  std::size_t back_face = 0;  // fixations whose ray met a one-sided surface from behind (not placed)
  double duration_s = 0;
  bool events_cached = false, gaze_cached = false, bake_cached = false, report_cached = false;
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
  bool summary_cached = false;  // subgroups, comparisons, tables, index and viewer unchanged
  std::string BriefReport() const;
};

Result<RunSummary> RunStudy(const Study& study, const RunOptions& options = {});

}  // namespace regard::studies
