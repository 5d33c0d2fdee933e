// ComputeSummary: every figure of the study's summary, before anything is written (summary.h).
#include "summary.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <set>

#include "regard/core/files.h"
#include "regard/heatmap/cpu_baker.h"
#include "regard/heatmap/export.h"

namespace regard::studies::internal {
namespace {

namespace fs = std::filesystem;

// Per target: the texels any participant attended, and each participant's attention mass there
// (the texel's value times the surface it stands for, TexelArea: targets of different resolutions
// compare, in the "objects" and "scene" rows) — the permutation test runs on these.
struct Sparse {
  std::vector<std::vector<std::uint32_t>> texels;       // per target
  std::vector<std::vector<std::vector<float>>> values;  // per target, per participant (empty: none)
};

Sparse MakeSparse(const std::vector<Maps>& maps, std::size_t targets, const std::vector<double>& texel_area) {
  Sparse s;
  s.texels.resize(targets);
  s.values.resize(targets);
  for (std::size_t t = 0; t < targets; ++t) {
    std::vector<char> any;
    for (const Maps& m : maps)
      if (!m[t].empty()) {
        any.resize(m[t].size(), 0);
        for (std::size_t k = 0; k < m[t].size(); ++k) any[k] |= m[t][k] != 0;
      }
    for (std::size_t k = 0; k < any.size(); ++k)
      if (any[k]) s.texels[t].push_back(static_cast<std::uint32_t>(k));
    for (const Maps& m : maps) {
      std::vector<float> v;
      if (!m[t].empty()) {
        v.reserve(s.texels[t].size());
        for (std::uint32_t k : s.texels[t]) v.push_back(static_cast<float>(m[t][k] * texel_area[t]));
      }
      s.values[t].push_back(std::move(v));
    }
  }
  return s;
}

// The mean map of `who` over target t's attended texels (kSceneRow: all targets in a row;
// kObjectsRow: one value per target, its total).
std::vector<double> MeanOf(const Sparse& s, const std::vector<std::size_t>& who, std::size_t t) {
  std::vector<double> out;
  if (t == kObjectsRow) {
    out.assign(s.texels.size(), 0.0);
    for (std::size_t tt = 0; tt < s.texels.size(); ++tt)
      for (std::size_t m : who)
        for (float v : s.values[tt][m]) out[tt] += v;
    for (double& x : out) x /= static_cast<double>(std::max<std::size_t>(1, who.size()));
    return out;
  }
  auto add = [&](std::size_t tt, std::size_t offset) {
    for (std::size_t m : who) {
      const std::vector<float>& v = s.values[tt][m];
      for (std::size_t k = 0; k < v.size(); ++k) out[offset + k] += v[k];
    }
  };
  if (t != kSceneRow) {
    out.assign(s.texels[t].size(), 0.0);
    add(t, 0);
  } else {
    std::size_t n = 0;
    for (const auto& x : s.texels) n += x.size();
    out.assign(n, 0.0);
    std::size_t off = 0;
    for (std::size_t tt = 0; tt < s.texels.size(); ++tt) add(tt, off), off += s.texels[tt].size();
  }
  for (double& x : out) x /= static_cast<double>(std::max<std::size_t>(1, who.size()));
  return out;
}

// Mean map of `who` on the covered texels of target t (for CC, which counts the zeros too).
std::vector<double> DenseMean(const std::vector<std::size_t>& who, const std::vector<Maps>& maps,
                              std::size_t t, const std::vector<std::uint8_t>& covered) {
  std::vector<double> out;
  for (std::size_t k = 0; k < covered.size(); ++k)
    if (covered[k]) {
      double v = 0;
      for (std::size_t m : who)
        if (!maps[m][t].empty()) v += maps[m][t][k];
      out.push_back(v / static_cast<double>(std::max<std::size_t>(1, who.size())));
    }
  return out;
}

// Each trial's figures, over its part of the analysed part [from, to).
std::vector<TrialFigures> TrialsOf(const std::vector<Segment>& trials,
                                   const std::vector<ViewingEvent>& events, Timestamp start, Timestamp from,
                                   Timestamp to) {
  std::vector<TrialFigures> out;
  for (const Segment& t : trials) {
    TrialFigures tf;
    tf.trial = t.trial, tf.condition = t.condition;
    tf.start_s = ToSeconds(t.start - start), tf.end_s = ToSeconds(t.end - start);
    const Timestamp a = std::max(t.start, from), b = std::min(t.end, to);
    tf.analysed_s = b > a ? ToSeconds(b - a) : 0.0;
    std::vector<ViewingEvent> own;
    for (const ViewingEvent& e : events)
      if (e.trial == t.trial) {
        own.push_back(e);
        tf.fixations += IsLook(e.type);
      }
    tf.objects = MeasureObjects(own, a);
    out.push_back(std::move(tf));
  }
  return out;
}

// The subgroup's members' measures of each object, as mean and SD over the members.
// `of(i)`: participant i's objects (over its whole analysed part, or in one condition).
std::vector<SubgroupObject> SubgroupObjects(
    const std::vector<std::size_t>& members,
    const std::function<const std::map<std::string, ObjectMeasures>&(std::size_t)>& of,
    const std::set<std::string>& objects) {
  std::vector<SubgroupObject> out;
  for (const std::string& obj : objects) {
    SubgroupObject so{obj, {}, 0};
    std::map<std::string, std::vector<double>> values;
    for (std::size_t i : members) {
      const std::map<std::string, ObjectMeasures>& own = of(i);
      const auto it = own.find(obj);
      const ObjectMeasures m = it == own.end() ? ObjectMeasures{} : it->second;
      for (const auto& [k, v] : MeasureList(m))
        if (std::isfinite(v)) values[k].push_back(v);
      so.lookers += it != own.end() && it->second.dwell_s > 0;
    }
    for (const auto& [k, zero] : MeasureList(ObjectMeasures{})) {
      const std::vector<double>& v = values[k];
      MeasureStats st{k, v.size(), kNaN, kNaN};
      const double n = static_cast<double>(v.size());
      st.mean = v.empty() ? kNaN : std::accumulate(v.begin(), v.end(), 0.0) / n;
      double ss = 0;
      for (double x : v) ss += (x - st.mean) * (x - st.mean);
      if (v.size() > 1) st.sd = std::sqrt(ss / (n - 1));
      so.measures.push_back(st);
    }
    out.push_back(std::move(so));
  }
  return out;
}

// The JS of every row between the subgroups, and its permutation p-value: p = (1 + shuffles at
// least as different) / (1 + shuffles); where there are no more distinct splits of the viewers than
// shuffles asked for, every split once instead: p = (splits at least as different, the observed
// one included) / splits, exact.
void PermutationTest(const Study& study, const Sparse& sparse, const std::vector<std::size_t>& a,
                     const std::vector<std::size_t>& b, ComparisonFigures* c) {
  std::vector<std::size_t> both = a;
  both.insert(both.end(), b.begin(), b.end());
  std::sort(both.begin(), both.end());
  c->disjoint = std::adjacent_find(both.begin(), both.end()) == both.end();
  c->testable = c->disjoint && !a.empty() && !b.empty() && study.permutations > 0;
  std::vector<double> exceed(c->rows.size(), 0);
  for (ComparisonRow& r : c->rows)
    r.js_tested = JensenShannon(MeanOf(sparse, a, r.target), MeanOf(sparse, b, r.target));
  double p_add = 1, p_den = 1.0 + study.permutations;
  c->splits = 1;
  for (std::size_t k = 0; k < a.size(); ++k)
    c->splits = c->splits * static_cast<double>(both.size() - k) / static_cast<double>(k + 1);
  c->exact = c->testable && c->splits <= study.permutations;
  if (!c->testable) return;
  auto tally = [&](const std::vector<std::size_t>& pa, const std::vector<std::size_t>& pb) {
    for (std::size_t r = 0; r < c->rows.size(); ++r) {
      const double js =
          JensenShannon(MeanOf(sparse, pa, c->rows[r].target), MeanOf(sparse, pb, c->rows[r].target));
      // A split that leaves one side without attention here is counted as at least as
      // different as observed (conservative: JS is undefined for an empty map).
      exceed[r] += !std::isfinite(js) || js >= c->rows[r].js_tested - 1e-12;
    }
  };
  std::vector<std::size_t> pa, pb;
  if (c->exact) {
    std::vector<char> pick(both.size(), 0);
    std::fill(pick.begin(), pick.begin() + static_cast<long>(a.size()), 1);
    do {  // every subset of |a| viewers, once
      pa.clear(), pb.clear();
      for (std::size_t i = 0; i < both.size(); ++i) (pick[i] ? pa : pb).push_back(both[i]);
      tally(pa, pb);
    } while (std::prev_permutation(pick.begin(), pick.end()));
    p_add = 0, p_den = c->splits;
  } else {
    std::mt19937_64 rng(study.seed);
    std::vector<std::size_t> pool = both;
    for (int k = 0; k < study.permutations; ++k) {
      for (std::size_t i = pool.size() - 1; i > 0; --i)  // Fisher–Yates, from the generator's bits
        std::swap(pool[i], pool[static_cast<std::size_t>(rng() % (i + 1))]);
      pa.assign(pool.begin(), pool.begin() + static_cast<long>(a.size()));
      pb.assign(pool.begin() + static_cast<long>(a.size()), pool.end());
      tally(pa, pb);
    }
  }
  for (std::size_t r = 0; r < c->rows.size(); ++r)
    if (std::isfinite(c->rows[r].js_tested)) c->rows[r].p = (p_add + exceed[r]) / p_den;
}

// The within-subject test of every row: per participant its two conditions' maps of the row.
void PairedTests(const Study& study, const Sparse& sparse, ComparisonFigures* c) {
  c->testable = !c->units_a.empty() && study.permutations > 0;
  for (ComparisonRow& r : c->rows) {
    std::vector<std::vector<double>> a, b;
    for (std::size_t k = 0; k < c->units_a.size(); ++k)
      a.push_back(MeanOf(sparse, {c->units_a[k]}, r.target)),
          b.push_back(MeanOf(sparse, {c->units_b[k]}, r.target));
    const PairedTest t = PairedPermutationTest(a, b, c->testable ? study.permutations : 0, study.seed);
    r.js_tested = t.js;
    r.p = t.p;
    if (t.flips > 0) c->exact = t.exact, c->splits = t.flips;
  }
}

// The mean of the units `who` per target, as `empty` is laid out.
heatmap::AttentionSet MeanSet(const std::vector<std::size_t>& who, const std::vector<Maps>& maps,
                              const heatmap::AttentionSet& empty) {
  heatmap::AttentionSet sum = SumOf(who, maps, empty), mean = empty;
  for (std::size_t t = 0; t < sum.textures.size() && !who.empty(); ++t) {
    const int r = mean.textures[t].resolution();
    for (int y = 0; y < r; ++y)
      for (int x = 0; x < r; ++x)
        if (const double v = sum.textures[t].At(x, y); v != 0)
          mean.textures[t].Add(x, y, v / static_cast<double>(who.size()));
  }
  return mean;
}

// The two sides of comparison `cmp`: a subgroup each (between), or within one subgroup its
// members' attention in either condition (their condition units).
Status Sides(const Study& study, const Comparison& cmp, StudySummary* f, ComparisonFigures* c) {
  const Subgroup &A = study.subgroups[cmp.a], &B = study.subgroups[cmp.b];
  c->a = cmp.a, c->b = cmp.b;
  if (!cmp.within()) {
    c->name = A.name + "-vs-" + B.name;
    c->label_a = A.name, c->label_b = B.name;
    c->about_a = A.filter.expression(), c->about_b = B.filter.expression();
    c->units_a = f->subgroups[cmp.a].members, c->units_b = f->subgroups[cmp.b].members;
    c->mean_a = f->subgroups[cmp.a].mean, c->mean_b = f->subgroups[cmp.b].mean;
    return OkStatus();
  }
  c->paired = true;
  // Conditions are named by the data (markers, tables): the folder gets a safe name.
  c->name = SafeFileName((A.name == "all" ? std::string() : A.name + ".") + cmp.condition_a + "-vs-" +
                         cmp.condition_b);
  c->label_a = cmp.condition_a, c->label_b = cmp.condition_b;
  const std::string of = A.name == "all" ? std::string("every participant") : "subgroup " + A.name;
  c->about_a = "condition " + cmp.condition_a + " of " + of;
  c->about_b = "condition " + cmp.condition_b + " of " + of;
  for (std::size_t i : f->subgroups[cmp.a].members) {
    const std::map<std::string, std::size_t>& units = f->participants[i].condition_unit;
    const auto ua = units.find(cmp.condition_a), ub = units.find(cmp.condition_b);
    if (ua == units.end() || ub == units.end())
      continue;  // a participant without both conditions has no pair
    c->units_a.push_back(ua->second), c->units_b.push_back(ub->second);
  }
  c->mean_a = MeanSet(c->units_a, f->maps, f->empty);
  c->mean_b = MeanSet(c->units_b, f->maps, f->empty);
  return OkStatus();
}

// Comparison `c` (its sides set): per target and over the whole scene, the similarity of the two
// sides' mean maps, the permutation test of their Jensen–Shannon divergence (over viewers, or
// within viewers), and the difference of the means.
void Compare(const Study& study, const StudySummary& f, const Sparse& sparse, ComparisonFigures* cp) {
  ComparisonFigures& c = *cp;
  const std::vector<std::size_t>&a = c.units_a, &b = c.units_b;
  const std::size_t T = f.empty.textures.size();
  for (std::size_t t = 0; t < T; ++t)
    if (!sparse.texels[t].empty()) c.rows.push_back({t, f.empty.names[t], {}, kNaN, kNaN});
  c.rows.push_back({kObjectsRow, "objects", {}, kNaN, kNaN});
  c.rows.push_back({kSceneRow, "scene", {}, kNaN, kNaN});
  if (c.paired)
    PairedTests(study, sparse, &c);
  else
    PermutationTest(study, sparse, a, b, &c);
  std::vector<double> target_p;
  for (std::size_t r = 0; r + 2 < c.rows.size(); ++r) target_p.push_back(c.rows[r].p);
  const std::vector<double> q = BenjaminiHochberg(target_p), holm = Holm(target_p);
  for (std::size_t r = 0; r + 2 < c.rows.size(); ++r) c.rows[r].q = q[r], c.rows[r].p_holm = holm[r];
  c.difference = f.empty;
  for (ComparisonRow& r : c.rows) {
    if (r.target == kSceneRow || r.target == kObjectsRow) {
      r.similarity = CompareMaps(MeanOf(sparse, a, r.target), MeanOf(sparse, b, r.target));
      continue;
    }
    const std::size_t t = r.target;
    r.similarity =
        CompareMaps(DenseMean(a, f.maps, t, f.coverage[t]), DenseMean(b, f.maps, t, f.coverage[t]));
    heatmap::AttentionTexture& diff = c.difference.textures[t];
    const int res = diff.resolution();
    for (int y = 0; y < res; ++y)
      for (int x = 0; x < res; ++x) {
        const double v = c.mean_a.textures[t].At(x, y) - c.mean_b.textures[t].At(x, y);
        c.diff_top = std::max(c.diff_top, std::abs(v));
        if (v != 0) diff.Add(x, y, v);
      }
  }
}

}  // namespace

fs::path ConditionFolder(const fs::path& attention, const std::string& condition) {
  return attention / "conditions" / SafeFileName(condition);
}

Status ReadMaps(const fs::path& dir, const heatmap::AttentionSet& empty, Maps* maps) {
  for (std::size_t t = 0; t < empty.textures.size(); ++t) {
    const fs::path f = dir / (SafeFileName(empty.names[t]) + ".exr");
    std::error_code ec;
    if (!fs::exists(f, ec)) continue;
    REGARD_ASSIGN_OR_RETURN(heatmap::ExrAttention e, heatmap::ReadAttentionExr(f.string()));
    if (e.resolution != empty.textures[t].resolution())
      return InvalidArgument(f.string() + ": " + std::to_string(e.resolution) + "² texels, expected " +
                             std::to_string(empty.textures[t].resolution()) +
                             "² (a stale file: delete the participant's folder)");
    (*maps)[t] = std::move(e.values);
  }
  return OkStatus();
}

ParticipantFigures FiguresOf(const Participant& p, const ParticipantOutcome& o, const ParticipantInput& in) {
  ParticipantFigures f;
  const std::vector<ViewingEvent>& events = *in.events;
  // Times from the start of the analysed part.
  f.from = in.start + FromSeconds(p.analysis_start_s);
  f.analysed_s =
      (p.analysis_end_s > 0 ? std::min(p.analysis_end_s, o.duration_s) : o.duration_s) - p.analysis_start_s;
  f.objects = MeasureObjects(events, f.from);
  f.by_dwell.assign(f.objects.begin(), f.objects.end());
  std::sort(f.by_dwell.begin(), f.by_dwell.end(),
            [](const auto& a, const auto& b) { return a.second.dwell_s > b.second.dwell_s; });
  for (const ViewingEvent& e : events)
    if (e.type == EventKind::kFixation) f.fixation_ms.push_back(1e3 * e.duration_s());
  if (in.trials)
    f.trials = TrialsOf(*in.trials, events, in.start, f.from, f.from + FromSeconds(f.analysed_s));
  for (const Segment& t : in.trials ? *in.trials : std::vector<Segment>{}) {
    if (t.condition.empty() || f.by_condition.count(t.condition)) continue;
    std::vector<ViewingEvent> own;
    for (const ViewingEvent& e : events)
      if (e.condition == t.condition) own.push_back(e);
    f.by_condition[t.condition] = MeasureObjects(own, std::max(t.start, f.from));  // trials in time order
  }
  std::vector<double> sorted = f.fixation_ms;
  std::sort(sorted.begin(), sorted.end());
  if (!sorted.empty()) {
    f.median_ms = sorted[sorted.size() / 2];
    f.mean_ms = std::accumulate(sorted.begin(), sorted.end(), 0.0) / static_cast<double>(sorted.size());
  }
  return f;
}

heatmap::AttentionSet SumOf(const std::vector<std::size_t>& who, const std::vector<Maps>& maps,
                            const heatmap::AttentionSet& empty) {
  heatmap::AttentionSet s = empty;
  for (std::size_t t = 0; t < s.textures.size(); ++t) {
    const int r = s.textures[t].resolution();
    for (std::size_t m : who) {
      const std::vector<float>& v = maps[m][t];
      if (v.empty()) continue;
      for (int y = 0; y < r; ++y)
        for (int x = 0; x < r; ++x)
          if (const float a = v[static_cast<std::size_t>(y) * r + x]; a != 0) s.textures[t].Add(x, y, a);
    }
  }
  return s;
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json Provenance(const Study& study, const std::string& study_hash) {
  return {{"version", REGARD_VERSION},
          {"name", study.name},
          {"study", study.path},
          {"study_hash", study_hash},
          {"scene", study.scene}};
}

Result<SceneBasis> MakeSceneBasis(const Study& study, const scene::Scene& scene,
                                  const scene::TargetSet& targets, scene::RayCaster& caster) {
  SceneBasis f;
  const std::size_t T = targets.targets.size();
  // The targets' resolutions and chart masks, from a baker over no events.
  const heatmap::BakeOptions& bo = study.pipeline.bake;
  REGARD_ASSIGN_OR_RETURN(heatmap::CpuBaker baker,
                          heatmap::CpuBaker::Create(scene, targets, &caster, nullptr, bo));
  baker.Bake({}, &f.empty);
  for (std::size_t t = 0; t < T; ++t) f.coverage.push_back(baker.Coverage(t));
  for (std::size_t t = 0; t < T; ++t)
    f.texel_area.push_back(heatmap::TexelArea(scene.meshes[static_cast<std::size_t>(targets.targets[t].mesh)],
                                              f.empty.textures[t].resolution(), bo.uv_set));
  // What limits the scene's maps: nodes left out of the targets, overlapping UVs, degenerate triangles.
  f.scene_warnings = scene.warnings;
  f.scene_warnings.insert(f.scene_warnings.end(), targets.warnings.begin(), targets.warnings.end());
  for (const std::string& w : baker.warnings()) f.scene_warnings.push_back(w);
  return f;
}

Result<StudySummary> ComputeSummary(const Study& study, const scene::Scene& scene,
                                    const scene::TargetSet& targets, const SceneBasis& basis,
                                    const fs::path& out, const std::vector<ParticipantInput>& in,
                                    RunSummary* summary) {
  StudySummary f;
  static_cast<SceneBasis&>(f) = basis;
  const std::size_t T = targets.targets.size(), N = study.participants.size();

  // Each participant's maps back from its EXRs: one that cannot be read fails that participant.
  f.maps.assign(N, Maps(T));
  f.participants.resize(N);
  for (std::size_t i = 0; i < N; ++i) {
    ParticipantOutcome& o = summary->participants[i];
    if (!o.status.ok()) continue;
    const fs::path dir = out / "participants" / study.participants[i].id / "attention";
    if (Status s = ReadMaps(dir, f.empty, &f.maps[i]); !s.ok()) {
      o.status = Status(s.code(), "summary: " + s.message());
      ++summary->failed;
      f.maps[i] = Maps(T);
      continue;
    }
    f.ok.push_back(i);
    f.participants[i] = FiguresOf(study.participants[i], o, in[i]);
  }
  // Each participant's attention in each of its conditions: units after the participants' maps.
  std::set<std::string> conditions;
  for (std::size_t i : f.ok) {
    const fs::path att = out / "participants" / study.participants[i].id / "attention";
    for (const auto& [cond, objects_in] : f.participants[i].by_condition) {
      Maps m(T);
      REGARD_RETURN_IF_ERROR(ReadMaps(ConditionFolder(att, cond), f.empty, &m));
      f.participants[i].condition_unit[cond] = f.maps.size();
      f.maps.push_back(std::move(m));
      conditions.insert(cond);
    }
  }

  // Subgroups: sums, and the mean per member on one colour scale over all of them.
  std::set<std::string> objects;
  for (const scene::Target& t : targets.targets)
    for (int node : t.nodes) objects.insert(scene.nodes[static_cast<std::size_t>(node)].name);
  for (const ParticipantFigures& p : f.participants)
    for (const auto& [name, m] : p.objects) objects.insert(name);
  f.objects.assign(objects.begin(), objects.end());
  std::vector<const heatmap::AttentionTexture*> all_means;
  for (const Subgroup& sg : study.subgroups) {
    SubgroupFigures g;
    for (std::size_t i : sg.members)
      if (std::find(f.ok.begin(), f.ok.end(), i) != f.ok.end()) g.members.push_back(i);
    g.sum = SumOf(g.members, f.maps, f.empty);
    g.mean = MeanSet(g.members, f.maps, f.empty);
    g.objects = SubgroupObjects(
        g.members,
        [&](std::size_t i) -> const std::map<std::string, ObjectMeasures>& {
          return f.participants[i].objects;
        },
        objects);
    for (const std::string& cond : conditions) {
      ConditionFigures cf;
      cf.condition = cond;
      std::vector<std::size_t> units;
      for (std::size_t i : g.members)
        if (const auto it = f.participants[i].condition_unit.find(cond);
            it != f.participants[i].condition_unit.end())
          cf.members.push_back(i), units.push_back(it->second);
      if (cf.members.empty()) continue;
      cf.sum = SumOf(units, f.maps, f.empty);
      cf.mean = MeanSet(units, f.maps, f.empty);
      cf.objects = SubgroupObjects(
          cf.members,
          [&](std::size_t i) -> const std::map<std::string, ObjectMeasures>& {
            return f.participants[i].by_condition.at(cond);
          },
          objects);
      g.conditions.push_back(std::move(cf));
    }
    f.subgroups.push_back(std::move(g));
  }
  for (const SubgroupFigures& g : f.subgroups)
    for (const auto& t : g.mean.textures) all_means.push_back(&t);
  f.top_mean = heatmap::TopValue(all_means, study.pipeline.color);

  f.comparisons.resize(study.comparisons.size());
  for (std::size_t k = 0; k < study.comparisons.size(); ++k)
    REGARD_RETURN_IF_ERROR(Sides(study, study.comparisons[k], &f, &f.comparisons[k]));
  const Sparse sparse = MakeSparse(f.maps, T, f.texel_area);
  for (ComparisonFigures& c : f.comparisons) Compare(study, f, sparse, &c);
  return f;
}

}  // namespace regard::studies::internal
