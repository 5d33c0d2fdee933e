// The study's summary stage (internal to studies/), in two parts: ComputeSummary works out every
// figure from the participants' stage outputs — subgroup sums and means, per-object measures and
// their subgroup statistics, comparisons with the permutation test — into a StudySummary, and the
// writers turn that into files: the tidy tables (WriteSummaryTables), and the pages, GLBs, renders,
// run.json and the web viewer (WriteSummaryPages). A change to what is computed lands in one place,
// and every writer reads the same figures.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/heatmap/bake.h"
#include "regard/scene/raycast.h"
#include "regard/scene/targets.h"
#include "regard/studies/run.h"
#include "regard/studies/stats.h"
#include "regard/studies/study.h"

namespace regard::studies::internal {

struct ParticipantInput {
  const Participant* participant = nullptr;
  const std::vector<ViewingEvent>* events = nullptr;  // with points of regard (empty if failed)
  Timestamp start = 0;                                // the recording's first sample
  const nlohmann::json* quality = nullptr;            // QualityJson, parsed
  const nlohmann::json* calibration = nullptr;        // the fit's summary, or null
  const std::vector<Segment>* trials = nullptr;       // the recording's trials (empty: none)
};

// A participant's attention per target, read back from its EXRs (resolution², row-major), empty
// where it attended nothing.
using Maps = std::vector<std::vector<float>>;

// One trial of a participant: its measures count from its start (or the analysed part's, if that
// is later), over its events inside the analysed part.
struct TrialFigures {
  std::string trial, condition;
  double start_s = 0, end_s = 0;                  // seconds from the recording's first sample
  double analysed_s = 0;                          // how much of it lies in the analysed part
  std::size_t fixations = 0;                      // fixations and pursuits
  std::map<std::string, ObjectMeasures> objects;  // the objects looked at in it
};

struct ParticipantFigures {
  Timestamp from = 0;                             // the start of the analysed part: what times count from
  double analysed_s = 0;                          // its length
  std::map<std::string, ObjectMeasures> objects;  // the objects it looked at
  std::vector<std::pair<std::string, ObjectMeasures>> by_dwell;  // the same, longest dwell first
  std::vector<double> fixation_ms;                               // each fixation's duration, in order
  double mean_ms = kNaN, median_ms = kNaN;
  std::vector<TrialFigures> trials;  // in time order; empty where the recording has none
  // Per condition of its trials: the objects looked at in that condition's trials, times counted
  // from the first of them (or the analysed part's start, if later).
  std::map<std::string, std::map<std::string, ObjectMeasures>> by_condition;
  std::map<std::string, std::size_t> condition_unit;  // its attention in each, in StudySummary::maps
};

// One measure of one object over a subgroup's members: an object a member never looked at counts
// as 0 s, 0 fixations, share 0 (times to first fixation only over those who did).
struct MeasureStats {
  std::string measure;
  std::size_t n = 0;
  double mean = kNaN, sd = kNaN;
};
struct SubgroupObject {
  std::string object;
  std::vector<MeasureStats> measures;  // in MeasureList's order
  std::size_t lookers = 0;             // members who looked at it
};

// A subgroup in one condition: its members who have trials in it.
struct ConditionFigures {
  std::string condition;
  std::vector<std::size_t> members;     // participants
  heatmap::AttentionSet sum, mean;      // of their attention in the condition
  std::vector<SubgroupObject> objects;  // their measures in the condition
};

struct SubgroupFigures {
  std::vector<std::size_t> members;          // the participants done, of the subgroup's
  heatmap::AttentionSet sum, mean;           // over its members; the mean per member
  std::vector<SubgroupObject> objects;       // StudySummary::objects' figures over the members
  std::vector<ConditionFigures> conditions;  // the study's conditions in which any member has trials
};

// Where a comparison's statistics are taken: a target, every target's total ("objects": where in
// the scene), or every texel of every target in a row ("scene": where on each object).
inline constexpr std::size_t kSceneRow = SIZE_MAX;
inline constexpr std::size_t kObjectsRow = SIZE_MAX - 1;

struct ComparisonRow {
  std::size_t target = 0;   // or kObjectsRow, kSceneRow
  std::string object;       // the target's name, "objects" or "scene"
  Similarity similarity;    // of the two subgroups' mean maps
  double js_tested = kNaN;  // JS of the mean attention masses the permutation test compares
  double p = kNaN;          // its permutation p-value (NaN: untested)
  // Over the comparison's targets (not the objects and scene rows, each a test of its own): the
  // Benjamini–Hochberg q-value and Holm's adjusted p.
  double q = kNaN, p_holm = kNaN;
};

struct ComparisonFigures {
  std::string name;          // "<a>-vs-<b>" (within a subgroup other than all: "<subgroup>.<a>-vs-<b>")
  std::size_t a = 0, b = 0;  // indices into Study::subgroups (within: both the subgroup's)
  // Within-subject (Comparison::within): each side is the members' attention in one condition,
  // paired by participant, and the test flips conditions inside each participant.
  bool paired = false;
  std::string label_a, label_b;  // the subgroups' names, or the conditions'
  std::string about_a, about_b;  // who each side is: the subgroup's filter, or "condition X of ..."
  // The units whose maps each side averages: participants (between), or a participant's attention
  // in one condition (StudySummary::maps beyond the participants'), units_a[k] paired with units_b[k].
  std::vector<std::size_t> units_a, units_b;
  heatmap::AttentionSet mean_a, mean_b;  // within: the sides' means (between: the subgroups' own)
  bool disjoint = true;                  // the subgroups share no member
  bool testable = false;                 // a permutation test was run
  bool exact = false;                    // over every split of the viewers (else random splits)
  double splits = 0;                     // the distinct splits of the viewers
  std::vector<ComparisonRow> rows;       // targets someone in either subgroup attended, then objects, scene
  double diff_top = 0;                   // the largest |mean a − mean b| over the compared targets
  heatmap::AttentionSet difference;      // mean a − mean b per compared target (others empty)
  const ComparisonRow& objects_row() const { return rows[rows.size() - 2]; }
  const ComparisonRow& scene_row() const { return rows.back(); }
};

// What every participant's report and the summary share, worked out once per run from the scene.
struct SceneBasis {
  heatmap::AttentionSet empty;  // one empty texture per target, at its resolution, with its name
  std::vector<std::vector<std::uint8_t>> coverage;  // per target: its charts' texels
  std::vector<double> texel_area;                   // per target (m², TexelArea)
  std::vector<std::string> scene_warnings;          // the loader's, the target selection's and the baker's
};
Result<SceneBasis> MakeSceneBasis(const Study& study, const scene::Scene& scene,
                                  const scene::TargetSet& targets, scene::RayCaster& caster);

struct StudySummary : SceneBasis {
  std::vector<std::size_t> ok;  // the participants done, whose figures follow
  // Per participant, then (for comparisons within participants) per participant and condition.
  std::vector<Maps> maps;
  std::vector<ParticipantFigures> participants;  // per participant (empty where not done)
  // Every object a participant could have looked at (each target's nodes) and any other anyone
  // did look at, sorted: the rows of every per-object table, zeros included.
  std::vector<std::string> objects;
  std::vector<SubgroupFigures> subgroups;
  double top_mean = 0;  // the colour scale's top, shared by every subgroup's mean
  std::vector<ComparisonFigures> comparisons;
};

// A participant's attention in one condition, beside its attention folder's own files:
// attention/conditions/<condition>/.
std::filesystem::path ConditionFolder(const std::filesystem::path& attention, const std::string& condition);

// A participant's textures back from its attention folder `dir` into maps[t] (empty where it
// attended nothing). Errors: a file that cannot be read, or of another resolution than `empty`'s.
Status ReadMaps(const std::filesystem::path& dir, const heatmap::AttentionSet& empty, Maps* maps);

// A participant's figures from its stage outputs.
ParticipantFigures FiguresOf(const Participant& p, const ParticipantOutcome& o, const ParticipantInput& in);

// Sums of the participants `who` per target, as `empty` (the summary's) is laid out.
heatmap::AttentionSet SumOf(const std::vector<std::size_t>& who, const std::vector<Maps>& maps,
                            const heatmap::AttentionSet& empty);

// Every figure of the summary. `summary` gives each participant's outcome; a participant whose
// textures cannot be read back (a file cut, or of another resolution) is marked failed there with
// the reason, and left out like any failed participant.
Result<StudySummary> ComputeSummary(const Study& study, const scene::Scene& scene,
                                    const scene::TargetSet& targets, const SceneBasis& basis,
                                    const std::filesystem::path& out,
                                    const std::vector<ParticipantInput>& participants, RunSummary* summary);

// tables/: participants.csv, objects.csv, subgroup_objects.csv, similarity.csv, provenance.json.
Status WriteSummaryTables(const Study& study, const StudySummary& figures, const RunSummary& summary,
                          const std::filesystem::path& out);

// Every subgroup's and comparison's files (report.html, GLBs, renders, textures, differences),
// then index.html, run.json and the web viewer (the participants' pages are their report stages');
// `progress` is told of each step done: ("subgroups", name, k of n), ("comparisons", name, k of n).
using PagesProgress =
    std::function<void(const std::string& step, const std::string& who, std::size_t done, std::size_t total)>;
Status WriteSummaryPages(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets,
                         const StudySummary& figures, const RunSummary& summary,
                         const std::filesystem::path& out, const PagesProgress& progress);

// A figure as JSON: null where it is not finite (NaN: no value; JSON has no NaN).
nlohmann::json Number(double v);

// The provenance every output names: regard's version, the study file and its hash, the scene.
nlohmann::json Provenance(const Study& study, const std::string& study_hash);

}  // namespace regard::studies::internal
