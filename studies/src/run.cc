#include "regard/studies/run.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "cache.h"
#include "participant_report.h"
#include "regard/core/events_tsv.h"
#include "regard/core/files.h"
#include "regard/core/hash.h"
#include "regard/core/suggest.h"
#include "regard/gaze/calibration.h"
#include "regard/ingest/quality.h"
#include "regard/scene/poses.h"
#include "regard/scene/write.h"
#include "regard/studies/stats.h"
#include "regard/studies/viewer.h"
#include "renders.h"
#include "report.h"
#include "summary.h"

namespace regard::studies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using internal::Number;

// What the summary stage leaves: every file of the results but the stages' records, the lock and
// temporary files (the participants' stage outputs included, which it reads).
std::vector<fs::path> SummaryOutputs(const fs::path& out) {
  std::vector<fs::path> files = internal::FilesUnder(out);
  std::erase_if(files, [](const fs::path& f) {
    const std::string name = f.filename().string();
    return f.extension() == ".key" || name == FolderLock::kFileName ||
           name.find(".tmp-") != std::string::npos;
  });
  return files;
}

// A recording's trials in events.json: seconds from its first sample, and the exact times.
json TrialsJson(const std::vector<Segment>& trials, Timestamp start) {
  json j = json::array();
  for (const Segment& t : trials)
    j.push_back({{"trial", t.trial},
                 {"condition", t.condition},
                 {"start_s", ToSeconds(t.start - start)},
                 {"end_s", ToSeconds(t.end - start)},
                 {"start_ns", t.start},
                 {"end_ns", t.end}});
  return j;
}
std::vector<Segment> TrialsFromJson(const json& j) {
  std::vector<Segment> out;
  if (!j.is_array()) return out;
  for (const json& t : j)
    out.push_back({t.value("trial", std::string()), t.value("condition", std::string()),
                   t.value("start_ns", Timestamp{0}), t.value("end_ns", Timestamp{0})});
  return out;
}

// What every participant's stages share.
struct Context {
  const Study* study = nullptr;
  fs::path out;
  std::string study_hash, scene_hash;
  scene::Scene scene;
  scene::TargetSet targets;
  std::optional<scene::RayCaster> caster;  // shared where nothing moves
  bool moves = false;
  std::vector<char> accept;                             // target nodes, for the point of regard
  std::optional<scene::WorldFromTracker> registration;  // the study's, of head and object poses, if any
  std::optional<internal::SceneBasis> basis;            // for the reports and the summary
  internal::ReportContext report;
};

struct Worker {
  std::optional<scene::RayCaster> own_caster;
  std::unique_ptr<heatmap::Baker> baker;  // static scenes: built once per worker (a gl one on its thread)
  std::unique_ptr<internal::Renders> renders;  // the reports' pictures, on the worker's own GL context
};

struct ParticipantData {
  StageSettings settings;
  std::string key_markers, key_events, key_gaze, key_bake, key_report;
  std::string head_poses;            // the head pose file the events stage reads ("": none)
  std::vector<Segment> trials;       // the recording's, in time order (none: one analysed part)
  scene::Motion motion;              // the scene's animations and the participant's object poses
  bool moves = false;                // whether anything in the scene moves for this participant
  std::vector<ViewingEvent> events;  // with points of regard
  Timestamp start = 0;
  json quality, calibration;
};

// The bytes of each "role=path" of a stage's input files, with its role.
Status AddFiles(const std::vector<std::string>& files, Hasher* h) {
  for (const std::string& f : files) {
    h->Add(f.substr(0, f.find('=') + 1) + "\n");
    REGARD_RETURN_IF_ERROR(h->AddFile(f.substr(f.find('=') + 1)));
  }
  return OkStatus();
}

Status Stage(const char* stage, Status s) {
  if (s.ok()) return s;
  return Status(s.code(), std::string(stage) + ": " + s.message());
}

class Runner {
 public:
  Runner(Context* c, const RunOptions& o) : c_(*c), o_(o) {}

  // Participant i's stages up to `last` (kParticipantStages' index), each passed one counted in
  // *passed.
  Status Participant(std::size_t i, Worker* w, ParticipantOutcome* out, ParticipantData* data, int last,
                     int* passed) {
    const Study& study = *c_.study;
    const studies::Participant& p = study.participants[i];
    out->id = p.id;
    *passed = 0;
    const fs::path dir = c_.out / "participants" / p.id;
    data->settings = SettingsOf(study, i);
    data->head_poses = p.head_poses;
    if (p.head_from_markers) {
      REGARD_RETURN_IF_ERROR(Stage("markers", Markers(p, dir, out, data)));
      Progress("markers", p.id, out->markers_cached);
    }
    REGARD_RETURN_IF_ERROR(Stage("events", Events(p, dir, out, data)));
    Progress("events", p.id, out->events_cached);
    if (++*passed > last) return OkStatus();
    REGARD_RETURN_IF_ERROR(Stage("gaze", Gaze(p, dir, w, out, data)));
    Progress("gaze", p.id, out->gaze_cached);
    if (++*passed > last) return OkStatus();
    REGARD_RETURN_IF_ERROR(Stage("bake", Bake(p, dir, w, out, data)));
    Progress("bake", p.id, out->bake_cached);
    if (++*passed > last) return OkStatus();
    REGARD_RETURN_IF_ERROR(Stage("report", Report(i, dir, w, out, data)));
    Progress("report", p.id, out->report_cached);
    ++*passed;
    return OkStatus();
  }

  void Progress(const std::string& stage, const std::string& who, bool cached) {
    std::lock_guard<std::mutex> lock(mu_);
    ++done_;
    if (o_.progress) o_.progress(stage, who, done_, total_, cached);
  }
  // A step of the summary, counted within itself (k of n subgroups, comparisons).
  void Step(const std::string& step, const std::string& who, std::size_t done, std::size_t total) {
    std::lock_guard<std::mutex> lock(mu_);
    if (o_.progress) o_.progress(step, who, done, total, false);
  }
  void SetTotal(std::size_t t) { total_ = t; }

 private:
  // The head poses from the scene video's markers (regard track-markers' work): head_poses.csv, the
  // pose file the events stage then reads, and tracking.csv, every frame's figures.
  Status Markers(const studies::Participant& p, const fs::path& dir, ParticipantOutcome* out,
                 ParticipantData* data) {
    const MarkerHeadPoses& m = *p.head_from_markers;
    REGARD_ASSIGN_OR_RETURN(const tracking::SceneVideo video,
                            tracking::FindSceneVideo(m.video.empty() ? p.recording : m.video));
    Hasher h;
    h.Add("regard " REGARD_VERSION " markers\n");
    REGARD_RETURN_IF_ERROR(h.AddFile(video.video));
    if (!video.times_file.empty()) REGARD_RETURN_IF_ERROR(h.AddFile(video.times_file));
    h.Add(data->settings.markers + "\n");
    REGARD_RETURN_IF_ERROR(AddFiles(data->settings.markers_files, &h));
    // The intrinsics given, else the recording's own (Pupil's world.intrinsics, Tobii's recording.g3).
    const std::string intrinsics = m.intrinsics.empty() ? video.intrinsics_file : m.intrinsics;
    if (intrinsics.empty())
      return InvalidArgument(
          "head_poses.intrinsics: missing, and the recording carries no world.intrinsics or "
          "recording.g3");
    if (m.intrinsics.empty()) REGARD_RETURN_IF_ERROR(h.AddFile(intrinsics));
    if (m.markers.empty()) h.Add("scene " + c_.scene_hash + "\n");  // the map is the scene's nodes
    data->key_markers = h.Hex();
    const fs::path poses = dir / "head_poses.csv", frames = dir / "tracking.csv";
    data->head_poses = poses.string();
    data->settings.events_files.push_back("head_poses=" + poses.string());
    out->markers_cached =
        internal::StageUnchanged(dir / "markers.key", data->key_markers, dir, {poses, frames});
    if (!out->markers_cached && reuse_only_) return NotRun(p, "events");
    if (out->markers_cached) {
      // The figures of the summary, from the frames file's rows (status is its third column).
      REGARD_ASSIGN_OR_RETURN(const std::string text, ReadWholeFile(frames));
      for (std::size_t at = text.find('\n'); at != std::string::npos && at + 1 < text.size();
           at = text.find('\n', at + 1)) {
        ++out->video_frames;
        const std::size_t status = text.find(',', text.find(',', at + 1) + 1) + 1;
        out->posed_frames += text.compare(status, 3, "ok,") == 0;
      }
      return OkStatus();
    }
    REGARD_ASSIGN_OR_RETURN(const tracking::CameraIntrinsics camera,
                            tracking::ReadCameraIntrinsics(intrinsics));
    tracking::MarkerMap map;
    if (!m.markers.empty()) {
      REGARD_ASSIGN_OR_RETURN(map, tracking::ReadMarkerMap(m.markers));
    } else {
      REGARD_ASSIGN_OR_RETURN(map, tracking::MarkerMapFromScene(c_.scene));
      if (map.markers.empty())
        return InvalidArgument(
            "the scene has no node named marker_<family>_<id>, and head_poses gives no markers file");
    }
    REGARD_ASSIGN_OR_RETURN(tracking::SceneVideoReader reader, tracking::SceneVideoReader::Open(video));
    tracking::TrackStats stats;
    REGARD_ASSIGN_OR_RETURN(const std::vector<tracking::TrackedFrame> track,
                            tracking::TrackMarkers(reader, map, camera, m.options, &stats));
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(poses, tracking::HeadPoseFileText(track)));
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(frames, tracking::FramesCsvText(track)));
    out->video_frames = stats.frames, out->posed_frames = stats.ok;
    return internal::WriteStageRecord(dir / "markers.key", data->key_markers, dir, {poses, frames});
  }

  Status Events(const studies::Participant& p, const fs::path& dir, ParticipantOutcome* out,
                ParticipantData* data) {
    REGARD_ASSIGN_OR_RETURN(fs::path recording, ingest::ResolveRecordingPath(p.recording));
    Hasher h;
    h.Add("regard " REGARD_VERSION " events\n");
    REGARD_RETURN_IF_ERROR(h.AddFile(recording));
    h.Add(data->settings.events + "\n");
    REGARD_RETURN_IF_ERROR(AddFiles(data->settings.events_files, &h));
    data->key_events = h.Hex();
    const fs::path events = dir / "events.tsv", info = dir / "events.json", quality = dir / "quality.json";
    if (internal::StageUnchanged(dir / "events.key", data->key_events, dir, {events, info, quality})) {
      auto j = ReadWholeFile(info);
      auto q = ReadWholeFile(quality);
      if (j.ok() && q.ok()) {
        const json ji = json::parse(*j, nullptr, false);
        data->quality = json::parse(*q, nullptr, false);
        if (!ji.is_discarded() && !data->quality.is_discarded()) {
          data->start = ji.value("recording_start_ns", Timestamp{0});
          data->calibration = ji.value("calibration", json(nullptr));
          out->samples = ji.value("samples", std::size_t{0});
          out->duration_s = ji.value("duration_s", 0.0);
          data->trials = TrialsFromJson(ji.value("trials", json::array()));
          out->events_cached = true;
          return OkStatus();
        }
      }
    }
    if (reuse_only_) return NotRun(p, "events");
    ingest::IngestOptions reading = p.reading;
    reading.skip_advice = "on_malformed: skip in the study file's participant or defaults";
    REGARD_ASSIGN_OR_RETURN(Recording rec, ingest::ReadRecording(recording, reading));
    if (!data->head_poses.empty()) {
      // Tracked from markers, the poses are in the scene's frame on the recording's clock already.
      scene::PoseFileOptions po = p.head_from_markers ? scene::PoseFileOptions{} : p.head_pose_options;
      if (!p.head_from_markers) po.world_from_tracker = c_.registration;
      REGARD_ASSIGN_OR_RETURN(auto poses, scene::ReadPoseFile(data->head_poses, po));
      if (!poses.count("head") && poses.size() != 1)
        return InvalidArgument(data->head_poses +
                               ": no node named 'head' (the head track must be called head)");
      if (poses.empty())
        return InvalidArgument(data->head_poses + ": no head pose (no frame of the scene video had a pose)");
      rec.head_poses = scene::ToPoseSamples(poses.count("head") ? poses.at("head") : poses.begin()->second);
    }
    if (!p.calibration.empty()) {
      REGARD_ASSIGN_OR_RETURN(gaze::Calibration cal, gaze::ReadCalibration(p.calibration));
      gaze::ApplyCalibration(cal, &rec);
    }
    data->calibration = nullptr;
    if (!p.calibration_targets.empty()) {
      // Fitted on this recording's own calibration segment; held-out targets validate it.
      const Timestamp first = rec.samples.time().empty() ? 0 : rec.samples.time().front();
      REGARD_ASSIGN_OR_RETURN(auto targets, gaze::ReadCalibrationTargets(p.calibration_targets, first));
      REGARD_ASSIGN_OR_RETURN(gaze::CalibrationResult fit,
                              gaze::FitCalibration(rec, targets, PipelineOf(*c_.study, p).calibration));
      gaze::ApplyCalibration(fit.calibration, &rec);
      REGARD_RETURN_IF_ERROR(gaze::WriteCalibration(fit.calibration, (dir / "calibration.json").string()));
      const gaze::CalibrationSummary& cs = fit.summary;
      json jt = json::array();
      for (const gaze::TargetResidual& r : cs.targets)
        jt.push_back({{"name", r.name},
                      {"held_out", r.held_out},
                      {"samples", r.samples},
                      {"mean_deg", {Number(r.mean_deg[0]), Number(r.mean_deg[1])}},
                      {"rms_deg", {Number(r.rms_deg[0]), Number(r.rms_deg[1])}}});
      data->calibration = {{"targets_file", p.calibration_targets},
                           {"fitted", cs.fitted},
                           {"frozen", cs.frozen},
                           {"fit_rms_deg", Number(cs.fit_rms_deg)},
                           {"held_out_rms_deg", Number(cs.held_out_rms_deg)},
                           {"held_out_mean_deg", Number(cs.held_out_mean_deg)},
                           {"targets", jt},
                           {"ceres", cs.ceres_report}};
    }
    const ingest::QualityReport q = ingest::MeasureQuality(rec);
    const fixations::DetectorConfig& detector = PipelineOf(*c_.study, p).detector;
    REGARD_ASSIGN_OR_RETURN(fixations::Detection d, fixations::Detect(rec, detector));
    data->start = rec.samples.time().empty() ? 0 : rec.samples.time().front();
    // Each event knows the trial it starts in.
    REGARD_ASSIGN_OR_RETURN(data->trials, SegmentRecording(rec, p.trials));
    for (ViewingEvent& e : d.events)
      if (const int k = SegmentAt(data->trials, e.start); k >= 0)
        e.trial = data->trials[static_cast<std::size_t>(k)].trial,
        e.condition = data->trials[static_cast<std::size_t>(k)].condition;
    out->samples = static_cast<std::size_t>(q.samples);
    out->duration_s = q.duration_s;
    REGARD_RETURN_IF_ERROR(WriteEventsTsv(d.events, data->start, events));
    const std::string qj = ingest::QualityJson(rec, q);
    data->quality = json::parse(qj);
    data->quality["detector_warnings"] = d.warnings;  // the detector's limits, beside the recording's
    json options = json::object();
    for (const auto& [key, value] : fixations::OptionValues(detector)) options[key] = value;
    data->quality["detector"] = {{"method", d.method}, {"preset", detector.preset}, {"options", options}};
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(quality, data->quality.dump(2)));
    const json ji = {{"recording_start_ns", data->start},
                     {"samples", q.samples},
                     {"duration_s", q.duration_s},
                     {"detector", d.method},
                     {"calibration", data->calibration},
                     {"settings", data->settings.events},
                     {"trials", TrialsJson(data->trials, data->start)},
                     {"version", REGARD_VERSION},
                     {"study_hash", c_.study_hash}};
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(info, ji.dump(2)));
    std::vector<fs::path> outputs{events, info, quality};
    if (!p.calibration_targets.empty()) outputs.push_back(dir / "calibration.json");
    return internal::WriteStageRecord(dir / "events.key", data->key_events, dir, outputs);
  }

  Status Gaze(const studies::Participant& p, const fs::path& dir, Worker* w, ParticipantOutcome* out,
              ParticipantData* data) {
    const Study& study = *c_.study;
    Hasher h;
    h.Add("regard " REGARD_VERSION " gaze\n" + data->key_events + "\n" + c_.scene_hash + "\n" +
          data->settings.gaze + "\n");
    REGARD_RETURN_IF_ERROR(AddFiles(data->settings.gaze_files, &h));
    data->key_gaze = h.Hex();
    // The scene as it moves for this participant (the bake needs it too, cached gaze or not).
    data->motion.animation_start = data->start + FromSeconds(p.animation_start_s);
    data->motion.loop = study.loop_animations;
    if (!p.object_poses.empty()) {
      scene::PoseFileOptions po;
      po.world_from_tracker = c_.registration;
      REGARD_ASSIGN_OR_RETURN(data->motion.tracks, scene::ReadNodeTracks(c_.scene, p.object_poses, po));
    }
    data->moves = c_.moves || !data->motion.tracks.empty();
    const fs::path por = dir / "por.tsv";
    if (internal::StageUnchanged(dir / "gaze.key", data->key_gaze, dir, {por})) {
      REGARD_ASSIGN_OR_RETURN(data->events, ReadEventsTsv(por));
      out->gaze_cached = true;
    } else {
      if (reuse_only_) return NotRun(p, "gaze");
      REGARD_ASSIGN_OR_RETURN(data->events, ReadEventsTsv(dir / "events.tsv"));
      // Only the analysed part of the recording (not its calibration, say).
      const Timestamp from = data->start + FromSeconds(p.analysis_start_s),
                      to = p.analysis_end_s > 0 ? data->start + FromSeconds(p.analysis_end_s)
                                                : std::numeric_limits<Timestamp>::max();
      std::erase_if(data->events, [&](const ViewingEvent& e) { return e.start < from || e.start >= to; });
      // With trials, only what happened in one.
      if (p.trials.kind != TrialSource::Kind::kNone)
        std::erase_if(data->events, [](const ViewingEvent& e) { return e.trial.empty(); });
      if (p.head_fixed)
        for (ViewingEvent& e : data->events) e.world_from_head = Rigid3d{};
      gaze::SceneView view;
      view.scene = &c_.scene;
      view.caster = Caster(w, data->moves);
      view.motion = data->moves ? &data->motion : nullptr;
      view.accept = c_.accept;
      gaze::LocateEvents(&data->events, &view, PipelineOf(*c_.study, p).gaze);
      REGARD_RETURN_IF_ERROR(WriteEventsTsv(data->events, data->start, por));
      REGARD_RETURN_IF_ERROR(internal::WriteStageRecord(dir / "gaze.key", data->key_gaze, dir, {por}));
    }
    for (const ViewingEvent& e : data->events) {
      if (!IsLook(e.type)) continue;
      ++out->fixations;
      out->located += e.point_of_regard.has_value();
      out->on_object += !e.object.empty();
      out->back_face += e.por_status == PorStatus::kBackFace;
    }
    return OkStatus();
  }

  Status Bake(const studies::Participant& p, const fs::path& dir, Worker* w, ParticipantOutcome* out,
              ParticipantData* data) {
    const Study& study = *c_.study;
    Hasher h;
    h.Add("regard " REGARD_VERSION " bake\n" + data->key_gaze + "\n" + data->settings.bake);
    data->key_bake = h.Hex();
    const fs::path att = dir / "attention";
    if (internal::StageUnchanged(dir / "bake.key", data->key_bake, dir, {att})) {
      out->bake_cached = true;
      return OkStatus();
    }
    if (reuse_only_) return NotRun(p, "bake");
    heatmap::BakeOptions bo = study.pipeline.bake;
    bo.jobs = jobs_per_bake_;
    const heatmap::Backend backend = study.pipeline.backend;
    std::unique_ptr<heatmap::Baker> local;
    heatmap::Baker* baker = nullptr;
    if (data->moves) {
      REGARD_ASSIGN_OR_RETURN(
          local, heatmap::MakeBaker(backend, c_.scene, c_.targets, Caster(w, true), &data->motion, bo));
      baker = local.get();
    } else {
      if (!w->baker) {
        REGARD_ASSIGN_OR_RETURN(
            w->baker, heatmap::MakeBaker(backend, c_.scene, c_.targets, Caster(w, false), nullptr, bo));
      }
      baker = w->baker.get();
    }
    heatmap::SetWriteOptions wo;
    wo.color = study.pipeline.color;
    wo.jobs = 1;
    wo.metadata = {{"units", "seconds of attention per texel"},
                   {"viewers", p.id},
                   {"settings", data->settings.bake},
                   {"baker", baker->backend()},
                   {"inputs_hash", data->key_bake},
                   {"study_hash", c_.study_hash},
                   {"version", REGARD_VERSION}};
    // Bakes `events` and writes the targets they attended into `folder` (an absent file is zero).
    auto bake_into = [&](const std::vector<ViewingEvent>& events, const fs::path& folder) -> Status {
      heatmap::AttentionSet set;
      baker->Bake(events, &set);
      return heatmap::WriteBakedSet(*baker, set, folder, wo, /*attended_only=*/true).status();
    };
    // Into a fresh folder, then swapped in: the attention folder is always one whole bake.
    const fs::path tmp = dir / "attention.partial";
    std::error_code ec;
    fs::remove_all(tmp, ec);
    REGARD_RETURN_IF_ERROR(bake_into(data->events, tmp));
    // And each condition's own, for the comparisons within participants.
    std::set<std::string> conditions;
    for (const ViewingEvent& e : data->events)
      if (!e.condition.empty()) conditions.insert(e.condition);
    for (const std::string& cond : conditions) {
      std::vector<ViewingEvent> own;
      for (const ViewingEvent& e : data->events)
        if (e.condition == cond) own.push_back(e);
      wo.metadata["condition"] = cond;
      REGARD_RETURN_IF_ERROR(bake_into(own, internal::ConditionFolder(tmp, cond)));
    }
    // And each trial's, where the study asks (outputs.trial_textures).
    for (const Segment& trial : study.trial_textures ? data->trials : std::vector<Segment>{}) {
      std::vector<ViewingEvent> own;
      for (const ViewingEvent& e : data->events)
        if (e.trial == trial.trial) own.push_back(e);
      wo.metadata["condition"] = trial.condition;
      wo.metadata["trial"] = trial.trial;
      REGARD_RETURN_IF_ERROR(bake_into(own, tmp / "trials" / SafeFileName(trial.trial)));
    }
    fs::remove_all(att, ec);
    fs::rename(tmp, att, ec);
    if (ec) return IoError(att.string() + ": cannot move the finished textures into place: " + ec.message());
    return internal::WriteStageRecord(dir / "bake.key", data->key_bake, dir, {att});
  }

  // The participant's page and the files beside it, from its stages' outputs alone.
  Status Report(std::size_t i, const fs::path& dir, Worker* w, ParticipantOutcome* out,
                ParticipantData* data) {
    const studies::Participant& p = c_.study->participants[i];
    Hasher h;
    h.Add("regard " REGARD_VERSION " report\n" + c_.study_hash + "\n" + data->key_bake + "\n");
    data->key_report = h.Hex();
    const std::vector<fs::path> required{dir / "participant.json", dir / "scene_attention.glb",
                                         dir / "report.html"};
    if (internal::StageUnchanged(dir / "report.key", data->key_report, dir, required)) {
      out->report_cached = true;
      return OkStatus();
    }
    if (reuse_only_) return NotRun(p, "report");
    if (!w->renders)
      w->renders =
          std::make_unique<internal::Renders>(*c_.study, c_.scene, c_.targets, c_.basis->coverage, nullptr);
    const internal::ParticipantInput in{
        &p, &data->events, data->start, &data->quality, &data->calibration, &data->trials};
    REGARD_ASSIGN_OR_RETURN(const std::vector<fs::path> written,
                            internal::WriteParticipantReport(c_.report, i, *out, in, w->renders.get()));
    return internal::WriteStageRecord(dir / "report.key", data->key_report, dir, written);
  }

  // The shared caster where nothing moves; where the scene moves, the worker's own (it is refitted).
  scene::RayCaster* Caster(Worker* w, bool moves) {
    if (!moves) return &*c_.caster;
    if (!w->own_caster) {
      auto rc = scene::RayCaster::Create(c_.scene);
      if (rc.ok()) w->own_caster.emplace(std::move(*rc));
    }
    return w->own_caster ? &*w->own_caster : &*c_.caster;
  }

  // A stage that --summary-only would have to run.
  Status NotRun(const studies::Participant& p, const char* stage) const {
    return Status(StatusCode::kNotFound, std::string("not run on the current inputs (regard run ") +
                                             c_.study->path + " --participant " + p.id + " --stage " + stage +
                                             " runs it)");
  }

 public:
  int jobs_per_bake_ = 1;
  bool reuse_only_ = false;  // --summary-only: a stage whose record does not hold is not run

 private:
  Context& c_;
  const RunOptions& o_;
  std::mutex mu_;
  std::size_t done_ = 0, total_ = 0;
};

}  // namespace

namespace {

// participants/<id>/<stage>.outcome.json: how the participant's stage ended and the figures that
// stage made — the same bytes for the same inputs, whichever run wrote it (a whole run or a stage
// job), so that the summary's record holds across them.
json OutcomeJson(const ParticipantOutcome& o, std::size_t stage, const Status& status) {
  json j = {
      {"participant", o.id}, {"stage", kParticipantStages[stage]}, {"status", status.ok() ? "ok" : "failed"}};
  if (!status.ok()) {
    j["code"] = static_cast<int>(status.code());
    j["error"] = status.message();
  } else if (stage == 0) {
    j["samples"] = o.samples;
    j["duration_s"] = o.duration_s;
    j["video_frames"] = o.video_frames;
    j["posed_frames"] = o.posed_frames;
  } else if (stage == 1) {
    j["fixations"] = o.fixations;
    j["located"] = o.located;
    j["on_object"] = o.on_object;
    j["back_face"] = o.back_face;
  }
  return j;
}

// The outcome files of the stages up to `last`: the first `passed` ok, the rest `status`.
Status WriteOutcomes(const fs::path& dir, const ParticipantOutcome& o, int last, int passed,
                     const Status& status) {
  for (int k = 0; k <= last; ++k) {
    const auto stage = static_cast<std::size_t>(k);
    const json j = OutcomeJson(o, stage, k < passed ? OkStatus() : status);
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(
        dir / (std::string(kParticipantStages[stage]) + ".outcome.json"), j.dump(2) + "\n"));
  }
  return OkStatus();
}

// The failure a stage run recorded in report.outcome.json (the last stage's), if it recorded one.
std::optional<Status> RecordedFailure(const fs::path& dir) {
  auto text = ReadWholeFile(dir / (std::string(std::end(kParticipantStages)[-1]) + ".outcome.json"));
  if (!text.ok()) return std::nullopt;
  const json j = json::parse(*text, nullptr, false);
  if (j.is_discarded() || j.value("status", "") != "failed") return std::nullopt;
  const int code = j.value("code", static_cast<int>(StatusCode::kInternal));
  if (code <= 0 || code > static_cast<int>(StatusCode::kInternal)) return std::nullopt;
  return Status(static_cast<StatusCode>(code), j.value("error", std::string("failed")));
}

// The participants a run works on (indices into the study's): all, or those `ids` name.
Result<std::vector<std::size_t>> Chosen(const Study& study, const std::vector<std::string>& ids) {
  std::vector<std::size_t> out;
  if (ids.empty()) {
    for (std::size_t i = 0; i < study.participants.size(); ++i) out.push_back(i);
    return out;
  }
  for (const std::string& id : ids) {
    const auto it = std::find_if(study.participants.begin(), study.participants.end(),
                                 [&](const Participant& p) { return p.id == id; });
    if (it == study.participants.end()) {
      std::vector<std::string> known;
      for (const Participant& p : study.participants) known.push_back(p.id);
      return NotFound(study.path + ": no participant '" + id + "'" + DidYouMean(id, known));
    }
    out.push_back(static_cast<std::size_t>(it - study.participants.begin()));
  }
  return out;
}

// One participant's turn in a run: its folder and the folder's lock (but for --summary-only, which
// writes nothing there), its stages, and their outcome files. The participant's own failure goes
// into out->status; what is returned is the run's (a folder locked by another run, or unwritable).
Status ParticipantTurn(const Context& c, Runner& runner, const Study& study, const RunOptions& o,
                       std::size_t i, int last, Worker* w, ParticipantOutcome* out, ParticipantData* data) {
  const fs::path dir = c.out / "participants" / study.participants[i].id;
  std::optional<FolderLock> lock;
  if (!o.summary_only) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) return IoError(dir.string() + ": cannot create the folder: " + ec.message());
    REGARD_ASSIGN_OR_RETURN(
        FolderLock held, FolderLock::Acquire(dir, "regard run " + study.path + " --participant " + out->id));
    lock.emplace(std::move(held));
  }
  int passed = 0;
  try {
    out->status = runner.Participant(i, w, out, data, last, &passed);
  } catch (const std::exception& e) {
    out->status = Internal(std::string("unexpected error: ") + e.what());
  }
  if (o.summary_only) {
    if (!out->status.ok())
      if (std::optional<Status> failed = RecordedFailure(dir)) out->status = *failed;
    return OkStatus();
  }
  return WriteOutcomes(dir, *out, last, passed, out->status);
}

// The last stage a run goes to, as an index into kParticipantStages: --stage's, or the last.
Result<int> LastStage(const RunOptions& o) {
  const auto *begin = std::begin(kParticipantStages), *end = std::end(kParticipantStages);
  if (o.stage.empty()) return static_cast<int>(end - begin) - 1;
  const auto* it = std::find(begin, end, o.stage);
  if (it == end) {
    std::string names;  // "events, gaze, bake or report"
    for (const auto* s = begin; s != end; ++s)
      names += (s == begin ? "" : s + 1 == end ? " or " : ", ") + std::string(*s);
    return InvalidArgument("--stage: expected " + names + ", got '" + o.stage + "'");
  }
  return static_cast<int>(it - begin);
}

// What every participant's stages share: the study file's hash, the scene and its hash (with its
// external buffers: a changed .bin is a changed scene), the registration, the targets and the
// shared caster.
Status LoadContext(const Study& study, Context* c) {
  Hasher h;
  REGARD_RETURN_IF_ERROR(h.AddFile(study.path));
  c->study_hash = h.Hex();
  scene::LoadOptions lo;
  lo.resource_folders = study.scene_resources;
  REGARD_ASSIGN_OR_RETURN(c->scene, scene::LoadScene(study.scene, lo));
  Hasher sh;
  REGARD_RETURN_IF_ERROR(sh.AddFile(study.scene));
  for (const std::string& f : c->scene.external_files) {
    std::string name = "\n";
    name += fs::path(f).lexically_relative(fs::path(study.scene).parent_path()).string();
    name += '\n';
    sh.Add(name);
    REGARD_RETURN_IF_ERROR(sh.AddFile(f));
  }
  c->scene_hash = sh.Hex();
  if (!study.registration.empty()) {
    REGARD_ASSIGN_OR_RETURN(c->registration, scene::ReadWorldFromTracker(study.registration));
  }
  scene::TargetOptions to;
  to.patterns = study.targets;
  to.uv_set = study.pipeline.bake.uv_set;
  to.share_instances = study.share_instances;
  REGARD_ASSIGN_OR_RETURN(c->targets, scene::SelectTargets(c->scene, to));
  if (c->targets.targets.empty())
    return InvalidArgument(study.scene + ": no target node has UVs to bake into (scene.targets in " +
                           study.path + ")");
  for (int t : c->targets.target_of_node) c->accept.push_back(t >= 0);
  c->moves = !c->scene.animations.empty();
  REGARD_ASSIGN_OR_RETURN(scene::RayCaster rc, scene::RayCaster::Create(c->scene));
  c->caster.emplace(std::move(rc));
  return OkStatus();
}

// Each worker holds a baker of its own, and the summary one more: refused before any starts if
// they cannot fit (textures: {resolution: 16384} asks 12 GB of one quad).
Status CheckBakeMemory(const Study& study, const Context& c, unsigned jobs) {
  const heatmap::BakeOptions& bo = study.pipeline.bake;
  const std::uint64_t one = heatmap::EstimateBakeBytes(c.scene, c.targets, bo), need = one * (jobs + 1);
  const std::uint64_t have = heatmap::AllowedBakeBytes(bo);
  if (need <= have) return OkStatus();
  return InvalidArgument(study.path + ": pipeline.textures: " + std::to_string(jobs) +
                         " bake(s) at once and the summary's need about " + std::to_string(need / 1000000) +
                         " MB, more than the " + std::to_string(have / 1000000) +
                         (bo.max_memory_bytes > 0 ? " MB allowed" : " MB this machine has") +
                         "; lower textures.resolution or max_resolution, or run with fewer --jobs");
}

// The participants `chosen`, `jobs` side by side, each through its stages up to `last`. What is
// returned is the run's own trouble (a folder locked or not writable), which stops the others; a
// participant's failure is in its outcome (and stops the others where strict).
Status RunParticipants(const Context& c, Runner& runner, const Study& study, const RunOptions& o,
                       const std::vector<std::size_t>& chosen, int last, unsigned jobs, RunSummary* summary,
                       std::vector<ParticipantData>* data) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex errors_mu;
  Status run_error;
  auto work = [&] {
    Worker w;
    for (std::size_t k; !stop && (k = next++) < chosen.size();) {
      const std::size_t i = chosen[k];
      ParticipantOutcome& out = summary->participants[i];
      out.id = study.participants[i].id;
      Status infra = ParticipantTurn(c, runner, study, o, i, last, &w, &out, &(*data)[i]);
      if (!infra.ok()) {
        const std::lock_guard<std::mutex> held(errors_mu);
        if (run_error.ok()) run_error = infra;
        stop = true;
      }
      if (!out.status.ok() && o.strict) stop = true;
    }
  };
  std::vector<std::thread> threads;
  for (unsigned j = 1; j < jobs; ++j) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  return run_error;
}

// A stage run's summary: the chosen participants only, in the study's order.
Result<RunSummary> StagedSummary(const RunOptions& o, const std::vector<std::size_t>& chosen,
                                 RunSummary summary) {
  std::vector<ParticipantOutcome> own;
  for (std::size_t i : chosen) own.push_back(std::move(summary.participants[i]));
  summary.participants = std::move(own);
  for (const ParticipantOutcome& p : summary.participants) {
    if (p.status.ok()) continue;
    ++summary.failed;
    if (o.strict) return Status(p.status.code(), p.id + ": " + p.status.message());
  }
  return summary;
}

// Everything after the participants — sums, comparisons, tables, index, viewer — unless its
// record holds: its key is the study file's, the summary settings' and every participant's report's.
Status Summarize(const Context& c, Runner& runner, const Study& study, const RunOptions& o,
                 const std::vector<ParticipantData>& data, RunSummary* summary) {
  const std::size_t n = study.participants.size();
  std::vector<std::size_t> ok;
  for (std::size_t i = 0; i < n; ++i) {
    ParticipantOutcome& p = summary->participants[i];
    if (p.id.empty())
      p.id = study.participants[i].id,
      p.status = Status(StatusCode::kInternal, "not run (strict: an earlier participant failed)");
    if (p.status.ok())
      ok.push_back(i);
    else
      ++summary->failed;
  }
  if (o.strict && summary->failed > 0) {
    for (const ParticipantOutcome& p : summary->participants)
      if (!p.status.ok()) return Status(p.status.code(), p.id + ": " + p.status.message());
  }
  Hasher hs;
  hs.Add("regard " REGARD_VERSION " summary\n" + c.study_hash + "\n" + SettingsOf(study, 0).summary + "\n");
  for (std::size_t i : ok) hs.Add(study.participants[i].id + "=" + data[i].key_report + "\n");
  const std::string summary_key = hs.Hex();
  if (internal::StageUnchanged(c.out / "summary.key", summary_key, c.out,
                               {c.out / "index.html", c.out / "run.json"})) {
    summary->summary_cached = true;
    return OkStatus();
  }
  std::vector<internal::ParticipantInput> inputs;
  for (std::size_t i = 0; i < n; ++i)
    inputs.push_back({&study.participants[i], &data[i].events, data[i].start, &data[i].quality,
                      &data[i].calibration, &data[i].trials});
  const std::size_t failed_before = summary->failed;
  REGARD_ASSIGN_OR_RETURN(
      internal::StudySummary figures,
      internal::ComputeSummary(study, c.scene, c.targets, *c.basis, c.out, inputs, summary));
  REGARD_RETURN_IF_ERROR(internal::WriteSummaryTables(study, figures, *summary, c.out));
  REGARD_RETURN_IF_ERROR(
      internal::WriteSummaryPages(study, c.scene, c.targets, figures, *summary, c.out,
                                  [&](const std::string& step, const std::string& who, std::size_t done,
                                      std::size_t total) { runner.Step(step, who, done, total); }));
  // A participant the summary failed (its textures unreadable though its stages' records hold) is
  // failed in these results only: no record, so that the next run looks again.
  if (summary->failed != failed_before) return OkStatus();
  return internal::WriteStageRecord(c.out / "summary.key", summary_key, c.out, SummaryOutputs(c.out));
}

}  // namespace

std::string RunSummary::BriefReport() const {
  std::size_t cached = 0;
  for (const ParticipantOutcome& p : participants)
    cached += p.markers_cached && p.events_cached && p.gaze_cached && p.bake_cached && p.report_cached;
  std::string s = std::to_string(participants.size() - failed) + " of " +
                  internal::Count(participants.size(), "participant", "participants") + " done (" +
                  std::to_string(cached) + " unchanged), " + std::to_string(failed) + " failed; results in " +
                  out;
  for (const ParticipantOutcome& p : participants)
    if (!p.status.ok()) s += "\n  " + p.id + " failed: " + p.status.message();
  return s;
}

Result<RunSummary> RunStudy(const Study& study, const RunOptions& o) {
  Context c;
  c.study = &study;
  c.out = fs::path(o.out.empty() ? study.out : o.out);
  if (o.summary_only && (!o.participants.empty() || !o.stage.empty()))
    return InvalidArgument(
        "--summary-only runs no participant's stage: give it without --participant and --stage");
  REGARD_ASSIGN_OR_RETURN(const int last, LastStage(o));
  // A stage run (--participant or --stage) has no summary, and locks only its participants' folders.
  const bool staged = !o.participants.empty() || !o.stage.empty();
  REGARD_ASSIGN_OR_RETURN(const std::vector<std::size_t> chosen, Chosen(study, o.participants));
  std::error_code ec;
  fs::create_directories(c.out, ec);
  if (ec) return IoError(c.out.string() + ": cannot create the output folder: " + ec.message());
  // One run a results folder: a second one on the same folder is refused, not interleaved.
  std::optional<FolderLock> lock;
  if (!staged) {
    REGARD_ASSIGN_OR_RETURN(FolderLock held, FolderLock::Acquire(c.out, "regard run " + study.path));
    lock.emplace(std::move(held));
  }
  REGARD_RETURN_IF_ERROR(LoadContext(study, &c));
  RunSummary summary;
  summary.out = c.out.string();
  summary.study_hash = c.study_hash;

  const std::size_t n = study.participants.size();
  summary.participants.resize(n);
  std::vector<ParticipantData> data(n);
  Runner runner(&c, o);
  runner.reuse_only_ = o.summary_only;
  const auto tracked =
      static_cast<std::size_t>(std::count_if(chosen.begin(), chosen.end(), [&](std::size_t i) {
        return study.participants[i].head_from_markers.has_value();
      }));
  // markers (where tracked) and the stages
  runner.SetTotal(static_cast<std::size_t>(last + 1) * chosen.size() + tracked);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned jobs = std::min<unsigned>(o.jobs > 0 ? static_cast<unsigned>(o.jobs) : cores,
                                           static_cast<unsigned>(std::max<std::size_t>(1, n)));
  runner.jobs_per_bake_ = o.bake_jobs > 0 ? o.bake_jobs : static_cast<int>(std::max(1u, cores / jobs));
  REGARD_RETURN_IF_ERROR(CheckBakeMemory(study, c, jobs));
  // The targets' empty textures and charts, which the reports and the summary share.
  if (!staged || last == static_cast<int>(std::size(kParticipantStages)) - 1) {
    REGARD_ASSIGN_OR_RETURN(internal::SceneBasis basis,
                            internal::MakeSceneBasis(study, c.scene, c.targets, *c.caster));
    c.basis.emplace(std::move(basis));
  }
  c.report = {&study,
              &c.scene,
              &c.targets,
              c.basis ? &*c.basis : nullptr,
              c.study_hash,
              c.out,
              FindViewerScript().ok()};
  REGARD_RETURN_IF_ERROR(RunParticipants(c, runner, study, o, chosen, last, jobs, &summary, &data));
  if (staged) return StagedSummary(o, chosen, std::move(summary));
  REGARD_RETURN_IF_ERROR(Summarize(c, runner, study, o, data, &summary));
  return summary;
}

}  // namespace regard::studies
