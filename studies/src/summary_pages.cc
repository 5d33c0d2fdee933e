// WriteSummaryPages: the study's pages, heat-mapped scenes, renders, run.json and web viewer, from
// its figures (summary.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "participant_report.h"
#include "regard/core/files.h"
#include "regard/heatmap/export.h"
#include "regard/heatmap/render.h"
#include "regard/scene/write.h"
#include "regard/studies/viewer.h"
#include "renders.h"
#include "report.h"
#include "summary.h"

namespace regard::studies::internal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// |v| of every texel of a signed set (a difference): where two maps differ, by how much.
heatmap::AttentionSet Magnitude(const heatmap::AttentionSet& d) {
  heatmap::AttentionSet m = d;
  for (heatmap::AttentionTexture& t : m.textures)
    for (int y = 0; y < t.resolution(); ++y)
      for (int x = 0; x < t.resolution(); ++x)
        if (const double v = t.At(x, y); v < 0) t.Add(x, y, -2 * v);
  return m;
}

// The writers, in the order they run: each participant's, each subgroup's and each comparison's
// files, then the index, run.json and the viewer. What later steps need of earlier ones (the index's
// rows, the viewer's views, the subgroups' pictures for the comparisons) they keep here.
class Pages {
 public:
  Pages(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets, const StudySummary& f,
        const RunSummary& summary, const fs::path& out)
      : study_(study),
        scene_(scene),
        targets_(targets),
        f_(f),
        summary_(summary),
        out_(out),
        provenance_(Provenance(study, summary.study_hash)),
        everyone_(SumOf(f.ok, f.maps, f.empty)),
        renders_(study, scene, targets, f.coverage, &everyone_),
        viewer_script_(FindViewerScript()),
        renders_note_(renders_.Note()) {}

  // A participant's row of the index and its view in the viewer (its page is its report stage's).
  void Participant(std::size_t i);
  Status Subgroup(std::size_t g);
  Status Comparison(const ComparisonFigures& c);
  Result<std::string> ComparisonPictures(const ComparisonFigures& c, const fs::path& dir);
  Status IndexAndViewer();

 private:
  // The targets' emissive layers in `dir` (those of `which`) as the overlays of a scene GLB.
  Result<std::vector<scene::TextureOverlay>> Overlays(const fs::path& dir, const std::string& suffix,
                                                      const std::string& label,
                                                      const std::vector<std::size_t>& which) const {
    return heatmap::ReadOverlays(targets_, which, dir, suffix, label, study_.pipeline.bake.uv_set);
  }

  const Study& study_;
  const scene::Scene& scene_;
  const scene::TargetSet& targets_;
  const StudySummary& f_;
  const RunSummary& summary_;
  const fs::path out_;
  const json provenance_;
  const heatmap::AttentionSet everyone_;  // the attention the shared scene view frames
  Renders renders_;
  const Result<std::string> viewer_script_;
  const std::string renders_note_;
  // The web viewer's views (run.json's "viewer" section; see viewer.h), and per view key, per
  // object, the figures it shows: [[label, value, digits, unit]].
  json views_ = json::array();
  std::map<std::string, json> view_stats_;
  json comparisons_ = json::array();  // run.json's "comparisons"
  std::string index_rows_, subgroup_rows_, comparison_rows_;
};

// The participant's row of the index and its view: the viewer shows its heat-mapped scene (its
// report stage's scene_attention.glb) with its figures per object.
void Pages::Participant(std::size_t i) {
  const studies::Participant& p = study_.participants[i];
  const ParticipantOutcome& o = summary_.participants[i];
  const std::string attrs = AttributesText(p);
  if (!o.status.ok()) {
    index_rows_ += "<tr><td>" + Escape(p.id) + "</td><td>" + Escape(attrs) +
                   "</td><td class=\"bad\" colspan=\"4\">failed: " + Escape(o.status.message()) +
                   "</td></tr>";
    return;
  }
  const ParticipantFigures& pf = f_.participants[i];
  index_rows_ += "<tr><td><a href=\"participants/" + Escape(p.id) + "/report.html\">" + Escape(p.id) +
                 "</a></td><td>" + Escape(attrs) + "</td><td>" + Cell(o.duration_s, 1) + " s</td><td>" +
                 std::to_string(pf.fixation_ms.size()) + "</td><td>" + std::to_string(o.on_object) +
                 "</td><td>" + std::to_string(pf.objects.size()) + "</td></tr>";
  const std::string key = "participant:" + p.id;
  const double own_top = heatmap::TopValue(SumOf({i}, f_.maps, f_.empty), study_.pipeline.color);
  views_.push_back({{"key", key},
                    {"kind", "participant"},
                    {"label", p.id},
                    {"glb", "participants/" + p.id + "/scene_attention.glb"},
                    {"page", "participants/" + p.id + "/viewer.html"},
                    {"top", Number(own_top)},
                    {"units", "seconds of attention per texel, this participant's own maximum at the top"},
                    {"units_short", "s"},
                    {"signed", false}});
  json& st = view_stats_[key] = json::object();
  for (const auto& [name, m] : pf.by_dwell)
    st[name] = json::array({json::array({"dwell time", Number(m.dwell_s), 2, "s"}),
                            json::array({"fixations", m.fixations, 0, ""}),
                            json::array({"first fixation after", Number(m.time_to_first_s), 2, "s"}),
                            json::array({"revisits", std::max(0, m.visits - 1), 0, ""}),
                            json::array({"share of dwell", Number(100 * m.share), 1, "%"})});
}

// The subgroup's summed textures (its PNGs show the mean per member on the shared scale), its
// heat-mapped scene, renders and view.
Status Pages::Subgroup(std::size_t g) {
  const studies::Subgroup& sg = study_.subgroups[g];
  const SubgroupFigures& fg = f_.subgroups[g];
  const fs::path dir = out_ / "subgroups" / sg.name;
  std::string ids;
  for (std::size_t i : fg.members) ids += (ids.empty() ? "" : ",") + study_.participants[i].id;
  heatmap::SetWriteOptions wo;
  wo.color = study_.pipeline.color;
  wo.emissive = true;
  // The PNGs show the mean per member: the sum's top is the shared mean top times the members.
  wo.top = f_.top_mean * static_cast<double>(std::max<std::size_t>(1, fg.members.size()));
  wo.metadata = {{"units", "seconds of attention per texel, summed over the subgroup's members"},
                 {"subgroup", sg.name},
                 {"filter", sg.filter.expression()},
                 {"members", std::to_string(fg.members.size())},
                 {"viewers", ids},
                 {"study_hash", summary_.study_hash},
                 {"version", REGARD_VERSION}};
  REGARD_RETURN_IF_ERROR(heatmap::WriteAttentionSet(fg.sum, f_.coverage, dir, wo));
  // And in each condition: the members with trials in it, summed, on the same scale per member.
  for (const ConditionFigures& cf : fg.conditions) {
    heatmap::SetWriteOptions cw = wo;
    cw.emissive = false;
    cw.top = f_.top_mean * static_cast<double>(cf.members.size());
    cw.metadata["condition"] = cf.condition;
    cw.metadata["members"] = std::to_string(cf.members.size());
    std::string who;
    for (std::size_t i : cf.members) who += (who.empty() ? "" : ",") + study_.participants[i].id;
    cw.metadata["viewers"] = who;
    REGARD_RETURN_IF_ERROR(
        heatmap::WriteAttentionSet(cf.sum, f_.coverage, ConditionFolder(dir, cf.condition), cw));
  }
  std::vector<std::size_t> every(f_.empty.textures.size());
  for (std::size_t t = 0; t < every.size(); ++t) every[t] = t;
  REGARD_ASSIGN_OR_RETURN(auto overlays, Overlays(dir, ".emissive.png", "attention ", every));
  REGARD_RETURN_IF_ERROR(
      scene::WriteSceneWithOverlays(scene_, overlays, (dir / "scene_attention.glb").string()));
  // Pictures of the mean per member, on the shared scale.
  REGARD_ASSIGN_OR_RETURN(
      const std::vector<Picture> pictures,
      renders_.Write(fg.mean, f_.top_mean, false, "mean attention per member, s per texel",
                     renders_.CamerasFor(fg.mean), dir / "renders"));
  const std::string key = "subgroup:" + sg.name;
  views_.push_back(
      {{"key", key},
       {"kind", "subgroup"},
       {"label", sg.name + " (" + Count(fg.members.size(), "viewer", "viewers") + ")"},
       {"glb", "subgroups/" + sg.name + "/scene_attention.glb"},
       {"page", "subgroups/" + sg.name + "/viewer.html"},
       {"top", Number(f_.top_mean)},
       {"units", "seconds of attention per texel, mean per viewer (one scale for every subgroup)"},
       {"units_short", "s"},
       {"signed", false}});
  for (const SubgroupObject& o : fg.objects) {
    if (o.lookers == 0) continue;
    std::map<std::string, double> mean;
    for (const MeasureStats& m : o.measures) mean[m.measure] = m.mean;
    view_stats_[key][o.object] = json::array(
        {json::array({"dwell time, mean per viewer", Number(mean["dwell_s"]), 2, "s"}),
         json::array({"fixations, mean per viewer", Number(mean["fixations"]), 1, ""}),
         json::array({"first fixation after (those who looked)", Number(mean["time_to_first_s"]), 2, "s"}),
         json::array({"share of dwell, mean", Number(100 * mean["share"]), 1, "%"}),
         json::array({"viewers who looked", o.lookers, 0, "of " + std::to_string(fg.members.size())})});
  }
  subgroup_rows_ +=
      "<tr><td>" + Escape(sg.name) + "</td><td>" + Escape(sg.filter.expression()) + "</td><td>" +
      std::to_string(fg.members.size()) + "</td><td><a href=\"subgroups/" + Escape(sg.name) +
      "/scene_attention.glb\">scene_attention.glb</a></td><td>" +
      Renders::Figures(
          {pictures.begin(), pictures.begin() + std::min<std::ptrdiff_t>(1, std::ssize(pictures))}, 320) +
      "</td></tr>";
  return OkStatus();
}

// Both sides of a comparison and their difference from the same cameras: the shared scene view,
// then close-ups of the targets where the sides differ most (the largest Σ |a − b|), captioned with
// their figures; a table for its page ("" without a difference or renders).
Result<std::string> Pages::ComparisonPictures(const ComparisonFigures& c, const fs::path& dir) {
  const std::string &A = c.label_a, &B = c.label_b;
  if (!(c.diff_top > 0)) return std::string();
  const heatmap::AttentionSet magnitude = Magnitude(c.difference);
  const std::vector<heatmap::Camera> cameras = renders_.CamerasFor(magnitude);
  REGARD_ASSIGN_OR_RETURN(
      std::vector<Picture> pa,
      renders_.Write(c.mean_a, f_.top_mean, false, "mean attention per member, s per texel", cameras,
                     dir / "renders" / SafeFileName(A)));
  REGARD_ASSIGN_OR_RETURN(
      std::vector<Picture> pb,
      renders_.Write(c.mean_b, f_.top_mean, false, "mean attention per member, s per texel", cameras,
                     dir / "renders" / SafeFileName(B)));
  REGARD_ASSIGN_OR_RETURN(std::vector<Picture> pd, renders_.Write(c.difference, c.diff_top, true,
                                                                  A + " - " + B + ", s per texel and viewer",
                                                                  cameras, dir / "renders"));
  for (Picture& p : pd)
    for (const ComparisonRow& r : c.rows)
      if (r.target < magnitude.textures.size() && r.object == p.caption)
        p.caption += ": sum |" + A + " - " + B + "| " + Cell(magnitude.textures[r.target].Sum(), 3) +
                     " s per viewer, JS " + Cell(r.similarity.js, 3) +
                     (std::isfinite(r.q) ? ", q " + Cell(r.q, 3) : std::string());
  std::string rows;
  for (std::size_t k = 0; k < pd.size() && k < pa.size() && k < pb.size(); ++k)
    rows += "<tr><td>" + Renders::Figures({pa[k]}, 320) + "</td><td>" + Renders::Figures({pb[k]}, 320) +
            "</td><td>" + Renders::Figures({pd[k]}, 320) + "</td></tr>";
  if (rows.empty()) return rows;
  return "<h2>The scene, and where they differ most</h2><table><tr><th>" + Escape(A) + "</th><th>" +
         Escape(B) + "</th><th>" + Escape(A) + " − " + Escape(B) + "</th></tr>" + rows + "</table>";
}

// The comparison's difference textures, scene and renders, its report.html and its rows of the
// index and run.json.
Status Pages::Comparison(const ComparisonFigures& c) {
  const std::string &A = c.label_a, &B = c.label_b;
  const std::vector<std::size_t>&a = c.units_a, &b = c.units_b;
  const fs::path dir = out_ / "comparisons" / c.name;
  std::error_code ec;
  fs::create_directories(dir, ec);
  // Each side's pictures: the subgroups' own (between), or, within, the mean of the members'
  // attention in each condition, written here on the subgroups' shared scale.
  fs::path side_a = out_ / "subgroups" / A, side_b = out_ / "subgroups" / B;
  if (c.paired) {
    side_a = dir / SafeFileName(A), side_b = dir / SafeFileName(B);
    for (const auto& [mean, folder] : {std::pair{&c.mean_a, side_a}, std::pair{&c.mean_b, side_b}}) {
      heatmap::SetWriteOptions wo;
      wo.color = study_.pipeline.color;
      wo.top = f_.top_mean;
      wo.metadata = {{"units", "seconds of attention per texel, the mean per participant in the condition"},
                     {"condition", folder == side_a ? A : B},
                     {"participants", std::to_string(a.size())},
                     {"study_hash", summary_.study_hash},
                     {"version", REGARD_VERSION}};
      REGARD_RETURN_IF_ERROR(heatmap::WriteAttentionSet(*mean, f_.coverage, folder, wo));
    }
  }
  std::string table;
  json jrows = json::array();
  std::vector<std::size_t> compared;
  for (const ComparisonRow& r : c.rows) {
    const Similarity& s = r.similarity;
    jrows.push_back({{"object", r.object},
                     {"cc", Number(s.cc)},
                     {"sim", Number(s.sim)},
                     {"kl_ab", Number(s.kl_ab)},
                     {"kl_ba", Number(s.kl_ba)},
                     {"js", Number(s.js)},
                     {"p_js", Number(r.p)},
                     {"q_js", Number(r.q)},
                     {"p_js_holm", Number(r.p_holm)}});
    std::string images = "<td></td><td></td><td></td>";
    if (r.target != kSceneRow && r.target != kObjectsRow) {
      const std::size_t t = r.target;
      const heatmap::AttentionTexture& diff = c.difference.textures[t];
      REGARD_RETURN_IF_ERROR(heatmap::WriteAttentionExr(
          diff, (dir / (SafeFileName(r.object) + ".diff.exr")).string(),
          {{"units", "seconds of attention per texel per viewer: mean of " + A + " minus mean of " + B},
           {"target", r.object},
           {"study_hash", summary_.study_hash},
           {"version", REGARD_VERSION}}));
      const fs::path diff_png = dir / (SafeFileName(r.object) + ".diff.png");
      REGARD_RETURN_IF_ERROR(
          heatmap::WriteDifferencePng(diff, c.diff_top, diff_png.string(), f_.coverage[t]));
      REGARD_RETURN_IF_ERROR(heatmap::WriteDifferencePng(
          diff, c.diff_top, (dir / (SafeFileName(r.object) + ".diff.emissive.png")).string(), f_.coverage[t],
          /*emissive=*/true));
      compared.push_back(t);
      images.clear();
      for (const fs::path& file : {side_a / (SafeFileName(r.object) + ".png"),
                                   side_b / (SafeFileName(r.object) + ".png"), diff_png}) {
        auto png = ReadWholeFile(file);
        images +=
            "<td>" + (png.ok() ? PngImage(*png, file.filename().string(), 96) : std::string()) + "</td>";
      }
    }
    table += "<tr><td>" + Escape(r.object) + "</td>" + images + "<td>" + Cell(s.cc) + "</td><td>" +
             Cell(s.sim) + "</td><td>" + Cell(s.kl_ab) + "</td><td>" + Cell(s.kl_ba) + "</td><td>" +
             Cell(s.js) + "</td><td>" + Cell(r.p, 3) + "</td><td>" + Cell(r.q, 3) +
             (r.q <= 0.05 ? " ✓" : "") + "</td></tr>";
  }
  const std::size_t viewers = c.paired ? a.size() : a.size() + b.size();
  std::string note;
  if (c.paired)
    note = !c.testable ? std::string(
                             "No permutation test (no participant has trials in both conditions, or "
                             "statistics.permutations is 0).")
           : c.exact ? "Exact within-subject permutation test: all " + Cell(c.splits, 0) +
                           " ways of swapping the " + Count(viewers, "participant's", "participants'") +
                           " two conditions; p is the share whose JS is at least the observed one."
                     : std::to_string(study_.permutations) + " random swaps of the " +
                           Count(viewers, "participant's", "participants'") + " two conditions (seed " +
                           std::to_string(study_.seed) +
                           "); p = (1 + swaps whose JS is at least the observed one) / (1 + swaps).";
  else
    note =
        c.exact ? "Exact permutation test: all " + Cell(c.splits, 0) + " splits of the " +
                      Count(viewers, "viewer", "viewers") +
                      " between the subgroups; p is the share of splits whose JS is at least the "
                      "observed one."
        : c.testable
            ? std::to_string(study_.permutations) + " random splits of the " +
                  Count(viewers, "viewer", "viewers") + " between the subgroups (seed " +
                  std::to_string(study_.seed) +
                  "); p = (1 + splits whose JS is at least the observed one) / (1 + splits)."
            : std::string(c.disjoint
                              ? "No permutation test (a subgroup is empty, or statistics.permutations is 0)."
                              : "No permutation test: the subgroups share members.");
  REGARD_ASSIGN_OR_RETURN(auto overlays, Overlays(dir, ".diff.emissive.png", "difference ", compared));
  REGARD_RETURN_IF_ERROR(
      scene::WriteSceneWithOverlays(scene_, overlays, (dir / "scene_difference.glb").string()));
  if (c.diff_top > 0)
    views_.push_back(
        {{"key", "difference:" + c.name},
         {"kind", "difference"},
         {"label", A + " − " + B},
         {"glb", "comparisons/" + c.name + "/scene_difference.glb"},
         {"page", "comparisons/" + c.name + "/viewer.html"},
         {"top", Number(c.diff_top)},
         {"units", "seconds per texel and viewer: red where " + A + " looked more, blue where " + B + " did"},
         {"units_short", "s"},
         {"signed", true},
         {"stats_from", c.paired ? json::array() : json::array({"subgroup:" + A, "subgroup:" + B})}});
  REGARD_ASSIGN_OR_RETURN(const std::string pictures_html, ComparisonPictures(c, dir));
  const std::string sides =
      c.paired
          ? Escape(c.about_a) + " against " + Escape(c.about_b) + ", the same " +
                Count(a.size(), "participant", "participants") + " (those with trials in both)."
          : Escape(A) + ": " + Escape(c.about_a) + " (" + Count(a.size(), "viewer", "viewers") + "); " +
                Escape(B) + ": " + Escape(c.about_b) + " (" + Count(b.size(), "viewer", "viewers") + ").";
  const std::string body =
      "<h1>" + Escape(A) + " vs " + Escape(B) + "</h1><p>" + sides + "</p><p class=\"note\">" + Escape(note) +
      " Maps: the mean per viewer, one colour scale for all subgroups; the difference in red where " +
      Escape(A) + " looked more, blue where " + Escape(B) + " did (full colour: " + Cell(c.diff_top, 4) +
      " s per texel and viewer). q: the targets' p-values adjusted for testing them all at once "
      "(Benjamini–Hochberg; ✓ where q ≤ 0.05, a false discovery rate of 5 %; similarity.csv also has Holm's "
      "adjusted p).</p>"
      "<table><tr><th>target</th><th>" +
      Escape(A) + "</th><th>" + Escape(B) + "</th><th>" + Escape(A) + " − " + Escape(B) +
      "</th><th>CC</th><th>SIM</th><th>KL(a‖b)</th><th>KL(b‖a)</th><th>JS</th><th>p(JS)</th><th>q</th></tr>" +
      table + "</table>" + pictures_html + renders_note_ +
      (c.diff_top > 0 ? ViewerFrame(viewer_script_.ok(), "viewer.html") : std::string());
  const std::string nav =
      NavLinks("../../index.html", study_.name,
               Present(dir, {{"scene_difference.glb", "scene_difference.glb"},
                             {"difference textures (.diff.exr, .diff.png)", "./"},
                             {"similarity.csv", "../../tables/similarity.csv"},
                             {"subgroup_objects.csv", "../../tables/subgroup_objects.csv"}}));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(
      dir / "report.html", Page("study: " + study_.name + " · " + A + " vs " + B, body, nav)));
  comparisons_.push_back({{"comparison", c.name},
                          {"kind", c.paired ? "within" : "between"},
                          {"a", A},
                          {"b", B},
                          {"viewers_a", a.size()},
                          {"viewers_b", b.size()},
                          {"permutations", c.testable ? (c.exact ? c.splits : study_.permutations) : 0},
                          {"exact", c.exact},
                          {"objects", jrows}});
  const ComparisonRow &ro = c.objects_row(), &rs = c.scene_row();
  comparison_rows_ += "<tr><td><a href=\"comparisons/" + Escape(c.name) + "/report.html\">" + Escape(A) +
                      " vs " + Escape(B) + (c.paired ? " (within)" : "") + "</a></td><td>" +
                      Cell(ro.js_tested) + "</td><td>" + Cell(ro.p) + "</td><td>" + Cell(rs.js_tested) +
                      "</td><td>" + Cell(rs.p) + "</td></tr>";
  return OkStatus();
}

// index.html, run.json (provenance, outcomes, comparisons, the viewer's views) and the viewer.
Status Pages::IndexAndViewer() {
  const std::size_t N = study_.participants.size();
  std::string body = "<h1>Study " + Escape(study_.name) + "</h1><p>" + std::to_string(f_.ok.size()) + " of " +
                     Count(N, "participant", "participants") + " done. Scene: " + Escape(study_.scene) +
                     ".</p>";
  if (!f_.scene_warnings.empty()) {
    body += "<p class=\"note\">The scene:";
    for (const std::string& w : f_.scene_warnings) body += "<br>" + Escape(w);
    body += "</p>";
  }
  body +=
      "<h2>Participants</h2><table><tr><th>participant</th><th>attributes</th><th>recording</"
      "th><th>fixations</th><th>on "
      "an object</th><th>objects</th></tr>" +
      index_rows_ + "</table>";
  body +=
      "<h2>Subgroups</h2><table><tr><th>subgroup</th><th>filter</th><th>viewers</th><th>heat-mapped "
      "scene</th><th>mean per viewer</th></tr>" +
      subgroup_rows_ + "</table>" + renders_note_;
  if (!comparison_rows_.empty())
    body +=
        "<h2>Comparisons</h2><p class=\"note\">JS between the subgroups' mean attention: over the objects "
        "(each "
        "target's total: where in the scene) and over every texel (where on each object), with permutation "
        "p-values."
        "</p><table><tr><th>comparison</th><th>JS objects</th><th>p</th><th>JS texels</th><th>p</th></tr>" +
        comparison_rows_ + "</table>";
  body +=
      "<h2>Tables</h2><p><a href=\"tables/participants.csv\">participants.csv</a>, <a "
      "href=\"tables/objects.csv\">objects.csv</a>, "
      "<a href=\"tables/subgroup_objects.csv\">subgroup_objects.csv</a>, <a "
      "href=\"tables/similarity.csv\">similarity.csv</a> "
      "(long format: read.csv or pandas.read_csv).</p><p class=\"note\">regard " REGARD_VERSION
      ", study file " +
      Escape(study_.path) + " (" + summary_.study_hash + ").</p>";
  json run = {{"provenance", provenance_},
              {"participants", json::array()},
              {"comparisons", comparisons_},
              {"scene_warnings", f_.scene_warnings}};
  for (const ParticipantOutcome& o : summary_.participants)
    run["participants"].push_back({{"id", o.id},
                                   {"status", o.status.ok() ? "ok" : "failed"},
                                   {"error", o.status.ok() ? "" : o.status.message()},
                                   {"samples", o.samples},
                                   {"fixations", o.fixations},
                                   {"on_object", o.on_object}});
  // The web viewer: subgroups first, then differences, then participants.
  std::stable_sort(views_.begin(), views_.end(), [](const json& a, const json& b) {
    auto rank = [](const json& v) {
      const std::string k = v["kind"];
      return k == "subgroup" ? 0 : k == "difference" ? 1 : 2;
    };
    return rank(a) < rank(b);
  });
  for (json& v : views_) v["stats"] = view_stats_.count(v["key"]) ? view_stats_[v["key"]] : json::object();
  // The legends' colours as CSS: the attention's map, and a difference as the renders draw it (zero:
  // the grey surface).
  auto css = [](const Result<std::vector<std::array<std::uint8_t, 3>>>& colours) {
    json stops = json::array();
    if (!colours.ok()) return stops;
    for (const auto& c : *colours) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "#%02x%02x%02x", c[0], c[1], c[2]);
      stops.push_back(hex);
    }
    return stops;
  };
  run["viewer"] = {{"colormap", css(heatmap::ColormapColours(study_.pipeline.color.colormap, 16))},
                   {"diverging", css(heatmap::DifferenceColours(17))},
                   {"views", views_}};
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(out_ / "run.json", run.dump(2)));
  const Status viewer = viewer_script_.ok() ? WriteViewer(out_) : viewer_script_.status();
  body += viewer.ok() ? "<h2>In 3D</h2><p><a href=\"viewer.html\">Open the web viewer</a>: every subgroup, "
                        "difference and participant on the heat-mapped scene, in any browser.</p>"
                      : "<p class=\"note\">No web viewer: " + Escape(viewer.message()) + ".</p>";
  return WriteFileAtomically(out_ / "index.html", Page("study: " + study_.name, body));
}

}  // namespace

Status WriteSummaryPages(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets,
                         const StudySummary& f, const RunSummary& summary, const fs::path& out,
                         const PagesProgress& progress) {
  auto tell = [&](const std::string& step, const std::string& who, std::size_t done, std::size_t total) {
    if (progress) progress(step, who, done, total);
  };
  Pages pages(study, scene, targets, f, summary, out);
  const std::size_t n = study.participants.size(), G = study.subgroups.size(), C = f.comparisons.size();
  for (std::size_t i = 0; i < n; ++i) pages.Participant(i);
  for (std::size_t g = 0; g < G; ++g) {
    REGARD_RETURN_IF_ERROR(pages.Subgroup(g));
    tell("subgroups", study.subgroups[g].name, g + 1, G);
  }
  for (std::size_t k = 0; k < C; ++k) {
    REGARD_RETURN_IF_ERROR(pages.Comparison(f.comparisons[k]));
    tell("comparisons", f.comparisons[k].name, k + 1, C);
  }
  return pages.IndexAndViewer();
}

}  // namespace regard::studies::internal
