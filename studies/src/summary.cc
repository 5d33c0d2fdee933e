#include "summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "regard/core/files.h"
#include "regard/heatmap/bake.h"
#include "regard/heatmap/export.h"
#include "regard/heatmap/render.h"
#include "regard/scene/write.h"
#include "regard/studies/stats.h"
#include "regard/studies/viewer.h"
#include "report.h"

namespace regard::studies::internal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// A participant's attention per target, read back from its EXRs (resolution², row-major), empty
// where it attended nothing.
using Maps = std::vector<std::vector<float>>;

// CSV: a field quoted where it must be; numbers in the shortest form that reads back, NA for NaN.
std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
std::string Csv(double v) {
  if (!std::isfinite(v)) return "NA";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// Sums of the participants `who` per target.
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

constexpr std::size_t kScene = SIZE_MAX;        // "every texel of every target, in a row"
constexpr std::size_t kObjects = SIZE_MAX - 1;  // "each target's total": where in the scene, not where on it

// The mean map of `who` over target t's attended texels (kScene: all targets in a row; kObjects:
// one value per target, its total).
std::vector<double> MeanOf(const Sparse& s, const std::vector<std::size_t>& who, std::size_t t) {
  std::vector<double> out;
  if (t == kObjects) {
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
  if (t != kScene) {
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

// Reviewer renders where OpenGL is available: every map of the study from the same cameras, chosen
// from everyone's attention, so that the pictures of two subgroups show the same views.
class Renders {
 public:
  Renders(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets,
          const heatmap::AttentionSet& everyone, const std::vector<std::vector<std::uint8_t>>& coverage)
      : coverage_(coverage) {
    if (!study.renders) {
      why_ = "off (outputs.renders: false)";
      return;
    }
    heatmap::RenderOptions o;
    o.width = study.render_width, o.height = study.render_height;
    o.color = study.pipeline.color;
    o.uv_set = study.pipeline.bake.uv_set;
    auto r = heatmap::Renderer::Create(scene, targets, o);
    if (!r.ok()) {
      why_ = r.status().message();
      return;
    }
    renderer_ = std::move(*r);
    rest_ = scene::RestState(scene);
    cameras_ = heatmap::AutoCameras(scene, targets, rest_, &everyone, static_cast<double>(o.width) / o.height,
                                    study.render_targets, o.uv_set);
  }
  const std::string& why() const { return why_; }  // why there are none ("" where there are)

  // `set` (or a signed difference) from every camera into dir/<camera>.png; top as the
  // Renderer's. Returns the pictures' files, the scene's first; none where renders are off.
  Result<std::vector<fs::path>> Write(const heatmap::AttentionSet& set, double top, bool difference,
                                      const fs::path& dir) {
    std::vector<fs::path> files;
    if (!renderer_ || cameras_.empty()) return files;
    REGARD_RETURN_IF_ERROR(difference ? renderer_->SetDifference(set, top, coverage_)
                                      : renderer_->SetAttention(&set, top, coverage_));
    std::error_code ec;
    fs::create_directories(dir, ec);
    for (const heatmap::Camera& c : cameras_) {
      REGARD_ASSIGN_OR_RETURN(heatmap::RenderImage image, renderer_->Render(c, rest_));
      files.push_back(dir / (SafeFileName(c.name) + (difference ? ".diff.png" : ".png")));
      REGARD_RETURN_IF_ERROR(heatmap::WriteRenderPng(image, files.back().string()));
    }
    return files;
  }

  // The pictures as figures for a page, each `width` pixels wide, captioned with the cameras' names;
  // files[i] is camera first + i's picture.
  std::string Figures(const std::vector<fs::path>& files, int width, std::size_t first = 0) const {
    std::string html;
    for (std::size_t i = 0; i < files.size() && first + i < cameras_.size(); ++i) {
      auto png = ReadWholeFile(files[i]);
      if (!png.ok()) continue;
      const std::string& name = cameras_[first + i].name;
      html += "<figure>" + PngImage(*png, name, width, false) + "<figcaption>" + Escape(name) +
              "</figcaption></figure>";
    }
    return html;
  }

 private:
  std::unique_ptr<heatmap::Renderer> renderer_;
  std::vector<heatmap::Camera> cameras_;
  scene::SceneState rest_;
  const std::vector<std::vector<std::uint8_t>>& coverage_;
  std::string why_;
};

struct ObjectRow {
  std::string participant, object;
  ObjectMeasures m;
};

}  // namespace

Status WriteSummary(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets,
                    scene::RayCaster& caster, const fs::path& out, const std::vector<std::size_t>& ok,
                    const RunSummary& summary, const std::vector<ParticipantInput>& in,
                    const std::function<void(const std::string&)>& progress) {
  const std::size_t T = targets.targets.size();
  // The targets' resolutions and chart masks, from a baker over no events.
  heatmap::BakeOptions bo = study.pipeline.bake;
  REGARD_ASSIGN_OR_RETURN(heatmap::CpuBaker baker,
                          heatmap::CpuBaker::Create(scene, targets, &caster, nullptr, bo));
  heatmap::AttentionSet empty;
  baker.Bake({}, &empty);
  std::vector<std::vector<std::uint8_t>> coverage;
  for (std::size_t t = 0; t < T; ++t) coverage.push_back(baker.Coverage(t));
  // What limits the scene's maps: nodes left out of the targets, overlapping UVs, degenerate triangles.
  std::vector<std::string> scene_warnings = scene.warnings;
  scene_warnings.insert(scene_warnings.end(), targets.warnings.begin(), targets.warnings.end());
  for (const std::string& w : baker.warnings()) scene_warnings.push_back(w);
  const json provenance = {{"version", REGARD_VERSION},
                           {"study", study.path},
                           {"study_hash", summary.study_hash},
                           {"scene", study.scene}};

  // Each participant's maps back from its EXRs.
  const std::size_t N = study.participants.size();
  std::vector<Maps> maps(N, Maps(T));
  for (std::size_t i : ok) {
    const fs::path dir = out / "participants" / study.participants[i].id / "attention";
    for (std::size_t t = 0; t < T; ++t) {
      const fs::path f = dir / (SafeFileName(empty.names[t]) + ".exr");
      std::error_code ec;
      if (!fs::exists(f, ec)) continue;
      REGARD_ASSIGN_OR_RETURN(heatmap::ExrAttention e, heatmap::ReadAttentionExr(f.string()));
      if (e.resolution != empty.textures[t].resolution())
        return InvalidArgument(f.string() + ": " + std::to_string(e.resolution) + "² texels, expected " +
                               std::to_string(empty.textures[t].resolution()) +
                               "² (a stale file: delete the participant's folder)");
      maps[i][t] = std::move(e.values);
    }
  }

  // Subgroups: sums, and the mean per member on one colour scale over all of them.
  std::vector<std::vector<std::size_t>> members(study.subgroups.size());
  std::vector<heatmap::AttentionSet> sums, means;
  for (std::size_t g = 0; g < study.subgroups.size(); ++g) {
    for (std::size_t i : study.subgroups[g].members)
      if (std::find(ok.begin(), ok.end(), i) != ok.end()) members[g].push_back(i);
    sums.push_back(SumOf(members[g], maps, empty));
    heatmap::AttentionSet mean = empty;
    for (std::size_t t = 0; t < T && !members[g].empty(); ++t) {
      const int r = mean.textures[t].resolution();
      for (int y = 0; y < r; ++y)
        for (int x = 0; x < r; ++x)
          if (const double v = sums[g].textures[t].At(x, y); v != 0)
            mean.textures[t].Add(x, y, v / static_cast<double>(members[g].size()));
    }
    means.push_back(std::move(mean));
  }
  std::vector<const heatmap::AttentionTexture*> all_means;
  for (const auto& m : means)
    for (const auto& t : m.textures) all_means.push_back(&t);
  const double top_mean = heatmap::TopValue(all_means, study.pipeline.color);
  Renders renders(study, scene, targets, SumOf(ok, maps, empty), coverage);
  const std::string renders_note =
      renders.why().empty() ? "" : "<p class=\"note\">Reviewer renders: " + Escape(renders.why()) + ".</p>";
  // The web viewer's views (run.json's "viewer" section; see viewer.h), filled in below.
  json views = json::array();
  std::map<std::string, json> view_stats;  // view key -> object -> [[label, value, digits, unit]]
  const auto viewer_script = FindViewerScript();
  auto viewer_frame = [&](const std::string& page) {
    return viewer_script.ok()
               ? "<h2>In 3D</h2><iframe src=\"" + page +
                     "\" style=\"width:100%;height:560px;border:1px solid #ddd\"></iframe><p><a "
                     "href=\"" +
                     page + "\">Open the viewer on its own</a></p>"
               : std::string();
  };

  // Per participant: the objects' measures, participant.json and report.html.
  std::vector<ObjectRow> object_rows;
  std::vector<std::map<std::string, ObjectMeasures>> measures(N);
  std::string index_rows;
  for (std::size_t i = 0; i < N; ++i) {
    const Participant& p = study.participants[i];
    const ParticipantOutcome& o = summary.participants[i];
    std::string attrs;
    for (const auto& [k, v] : p.attributes)
      if (k != "id") attrs += (attrs.empty() ? "" : ", ") + k + " " + v.text;
    if (!o.status.ok()) {
      index_rows += "<tr><td>" + Escape(p.id) + "</td><td>" + Escape(attrs) +
                    "</td><td class=\"bad\" colspan=\"4\">failed: " + Escape(o.status.message()) +
                    "</td></tr>";
      continue;
    }
    const std::vector<ViewingEvent>& events = *in[i].events;
    // Times from the start of the analysed part.
    const Timestamp from = in[i].start + FromSeconds(p.analysis_start_s);
    const double analysed_s =
        (p.analysis_end_s > 0 ? std::min(p.analysis_end_s, o.duration_s) : o.duration_s) - p.analysis_start_s;
    measures[i] = MeasureObjects(events, from);
    std::vector<std::pair<std::string, ObjectMeasures>> by_dwell(measures[i].begin(), measures[i].end());
    std::sort(by_dwell.begin(), by_dwell.end(),
              [](const auto& a, const auto& b) { return a.second.dwell_s > b.second.dwell_s; });
    for (const auto& [name, m] : by_dwell) object_rows.push_back({p.id, name, m});
    std::vector<double> durations_ms;
    for (const ViewingEvent& e : events)
      if (e.type == EventKind::kFixation) durations_ms.push_back(1e3 * e.duration_s());
    std::vector<double> sorted = durations_ms;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.empty() ? kNaN : sorted[sorted.size() / 2];
    const double mean = sorted.empty() ? kNaN
                                       : std::accumulate(sorted.begin(), sorted.end(), 0.0) /
                                             static_cast<double>(sorted.size());
    json objects = json::array();
    for (const auto& [name, m] : by_dwell) {
      json jo = {{"object", name}};
      for (const auto& [k, v] : MeasureList(m)) jo[k] = Number(v);
      objects.push_back(jo);
    }
    json attributes = json::object();
    for (const auto& [k, v] : p.attributes)
      if (k != "id") attributes[k] = v.number ? json(*v.number) : json(v.text);
    const json report = {{"participant", p.id},
                         {"attributes", attributes},
                         {"provenance", provenance},
                         {"recording", in[i].quality ? *in[i].quality : json(nullptr)},
                         {"calibration", in[i].calibration ? *in[i].calibration : json(nullptr)},
                         {"fixations",
                          {{"count", durations_ms.size()},
                           {"mean_ms", Number(mean)},
                           {"median_ms", Number(median)},
                           {"located", o.located},
                           {"on_object", o.on_object},
                           {"back_face", o.back_face}}},
                         {"objects", objects}};
    const fs::path dir = out / "participants" / p.id;
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(dir / "participant.json", report.dump(2)));
    // The page.
    const json& q = report["recording"];
    std::string body = "<h1>Participant " + Escape(p.id) + "</h1><p>" + Escape(attrs) + "</p>";
    body += "<h2>Recording and data quality</h2><table>";
    auto row = [&](const std::string& k, const std::string& v) {
      body += "<tr><td>" + Escape(k) + "</td><td>" + Escape(v) + "</td></tr>";
    };
    if (q.is_object()) {
      row("device / format", q.value("device", std::string()) + " / " + q.value("format", std::string()));
      row("duration",
          Cell(q.value("duration_s", 0.0), 1) + " s, " + std::to_string(q.value("samples", 0)) + " samples");
      row("measured rate", Cell(q.value("measured_rate_hz", kNaN), 1) + " Hz");
      if (q.contains("eyes"))
        for (const auto& [eye, e] : q["eyes"].items()) {
          const double s2s =
              e["precision_rms_s2s_deg"].is_number() ? e["precision_rms_s2s_deg"].get<double>() : kNaN;
          const double sd = e["precision_std_deg"].is_number() ? e["precision_std_deg"].get<double>() : kNaN;
          row(eye + " eye", "data loss " + Cell(100 * e.value("loss_share", 0.0), 1) +
                                " %, precision RMS-S2S " + Cell(s2s, 3) + "°, STD " + Cell(sd, 3) + "°");
        }
    }
    if (q.is_object() && q.contains("detector_warnings"))
      for (const json& w : q["detector_warnings"])
        if (w.is_string()) row("detector warning", w.get<std::string>());
    if (!p.calibration.empty()) row("calibration", p.calibration);
    if (p.analysis_start_s > 0 || p.analysis_end_s > 0)
      row("analysed", Cell(p.analysis_start_s, 1) + " s to " +
                          (p.analysis_end_s > 0 ? Cell(p.analysis_end_s, 1) + " s" : "the end"));
    body += "</table>";
    const json* cal = in[i].calibration;
    if (cal && cal->is_object()) {
      auto num = [&](const char* k) { return (*cal)[k].is_number() ? (*cal)[k].get<double>() : kNaN; };
      body += "<h2>Calibration and validation</h2><p>Fitted on the recording's calibration targets (" +
              Escape(cal->value("targets_file", std::string())) + "): RMS " + Cell(num("fit_rms_deg"), 2) +
              "° on the fitted targets; held out: accuracy " + Cell(num("held_out_mean_deg"), 2) + "°, RMS " +
              Cell(num("held_out_rms_deg"), 2) +
              "°.</p><table><tr><th>target</th><th>use</th><th>samples</th><th>left "
              "mean °</th><th>right mean °</th><th>left RMS °</th><th>right RMS °</th></tr>";
      for (const json& t : (*cal)["targets"]) {
        auto eye = [&](const char* k, int e) { return t[k][e].is_number() ? t[k][e].get<double>() : kNaN; };
        body += "<tr><td>" + Escape(t.value("name", std::string())) + "</td><td>" +
                (t.value("held_out", false) ? "validation" : "fit") + "</td><td>" +
                std::to_string(t.value("samples", 0)) + "</td><td>" + Cell(eye("mean_deg", 0), 2) +
                "</td><td>" + Cell(eye("mean_deg", 1), 2) + "</td><td>" + Cell(eye("rms_deg", 0), 2) +
                "</td><td>" + Cell(eye("rms_deg", 1), 2) + "</td></tr>";
      }
      std::string fitted, frozen;
      for (const json& f : (*cal)["fitted"]) fitted += (fitted.empty() ? "" : "; ") + f.get<std::string>();
      for (const json& f : (*cal)["frozen"]) frozen += (frozen.empty() ? "" : "; ") + f.get<std::string>();
      body += "</table><p class=\"note\">Fitted: " + Escape(fitted) +
              (frozen.empty() ? "" : ". Held fixed: " + Escape(frozen)) + ". " +
              Escape(cal->value("ceres", std::string())) + "</p>";
    }
    body +=
        "<h2>Fixations</h2><p>" + std::to_string(durations_ms.size()) + " fixations, mean " + Cell(mean, 0) +
        " ms, median " + Cell(median, 0) + " ms; " + std::to_string(o.located) + " placed in the scene, " +
        std::to_string(o.on_object) + " on an object." +
        (o.back_face ? " " + std::to_string(o.back_face) +
                           " met a surface from behind and were not placed: the head inside an object, or a "
                           "model whose faces point the wrong way (docs/gaze.md)."
                     : std::string()) +
        "</p>" + Histogram(durations_ms, 50, "ms");
    std::vector<std::pair<std::string, double>> bars;
    std::vector<std::string> rows;
    for (const auto& [name, m] : by_dwell)
      if (bars.size() < 20) bars.push_back({name, m.dwell_s}), rows.push_back(name);
    body += "<h2>Dwell time per object</h2>" + BarChart(bars, "s");
    body += "<h2>Timeline</h2><p class=\"note\">Fixations on the 20 objects looked at longest.</p>" +
            Timeline(events, from, analysed_s, rows);
    body +=
        "<h2>Objects</h2><table><tr><th>object</th><th>dwell s</th><th>fixations</th><th>first after "
        "s</th><th>first "
        "fixation s</th><th>revisits</th><th>share</th></tr>";
    for (const auto& [name, m] : by_dwell)
      body += "<tr><td>" + Escape(name) + "</td><td>" + Cell(m.dwell_s, 2) + "</td><td>" +
              std::to_string(m.fixations) + "</td><td>" + Cell(m.time_to_first_s, 2) + "</td><td>" +
              Cell(m.first_fixation_s, 3) + "</td><td>" + std::to_string(std::max(0, m.visits - 1)) +
              "</td><td>" + Cell(100 * m.share, 1) + " %</td></tr>";
    body += "</table><h2>Attention on each attended target</h2><div class=\"maps\">";
    for (std::size_t t = 0; t < T; ++t) {
      if (maps[i][t].empty()) continue;
      auto png = ReadWholeFile(dir / "attention" / (SafeFileName(empty.names[t]) + ".png"));
      if (!png.ok()) continue;
      body += "<figure>" + PngImage(*png, empty.names[t], 160) + "<figcaption>" + Escape(empty.names[t]) +
              "</figcaption></figure>";
    }
    const heatmap::AttentionSet own = SumOf({i}, maps, empty);
    REGARD_ASSIGN_OR_RETURN(std::vector<fs::path> pictures, renders.Write(own, 0, false, dir / "renders"));
    {
      // The participant's heat-mapped scene: its attended targets' emissive layers, on its own scale.
      std::vector<const heatmap::AttentionTexture*> all;
      for (const auto& t : own.textures) all.push_back(&t);
      const double own_top = heatmap::TopValue(all, study.pipeline.color);
      std::vector<scene::TextureOverlay> overlays;
      for (std::size_t t = 0; t < T; ++t) {
        if (maps[i][t].empty()) continue;
        const fs::path f = dir / "attention" / (SafeFileName(empty.names[t]) + ".emissive.png");
        REGARD_RETURN_IF_ERROR(heatmap::WriteEmissivePng(own.textures[t], own_top, study.pipeline.color,
                                                         f.string(), coverage[t]));
        REGARD_ASSIGN_OR_RETURN(std::string png, ReadWholeFile(f));
        overlays.push_back(
            {targets.targets[t].nodes, {png.begin(), png.end()}, "attention " + empty.names[t], bo.uv_set});
      }
      REGARD_RETURN_IF_ERROR(
          scene::WriteSceneWithOverlays(scene, overlays, (dir / "scene_attention.glb").string()));
      const std::string key = "participant:" + p.id;
      views.push_back({{"key", key},
                       {"kind", "participant"},
                       {"label", p.id},
                       {"glb", "participants/" + p.id + "/scene_attention.glb"},
                       {"page", "participants/" + p.id + "/viewer.html"},
                       {"top", Number(own_top)},
                       {"units", "seconds of attention per texel, this participant's own maximum at the top"},
                       {"units_short", "s"},
                       {"signed", false}});
      json st = json::object();
      for (const auto& [name, m] : by_dwell)
        st[name] = json::array({json::array({"dwell time", Number(m.dwell_s), 2, "s"}),
                                json::array({"fixations", m.fixations, 0, ""}),
                                json::array({"first fixation after", Number(m.time_to_first_s), 2, "s"}),
                                json::array({"revisits", std::max(0, m.visits - 1), 0, ""}),
                                json::array({"share of dwell", Number(100 * m.share), 1, "%"})});
      view_stats[key] = st;
    }
    if (!pictures.empty())
      body += "</div><h2>The scene</h2><div class=\"maps\">" + renders.Figures(pictures, 480);
    body += "</div>" + renders_note + viewer_frame("viewer.html") +
            "<p class=\"note\">Colours: " + Escape(study.pipeline.color.colormap) +
            ", this participant's own maximum at the top. regard " REGARD_VERSION ", study " +
            summary.study_hash + ".</p>";
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(dir / "report.html", Page("regard: " + p.id, body)));
    index_rows += "<tr><td><a href=\"participants/" + Escape(p.id) + "/report.html\">" + Escape(p.id) +
                  "</a></td><td>" + Escape(attrs) + "</td><td>" + Cell(o.duration_s, 1) + " s</td><td>" +
                  std::to_string(durations_ms.size()) + "</td><td>" + std::to_string(o.on_object) +
                  "</td><td>" + std::to_string(measures[i].size()) + "</td></tr>";
    if (progress) progress(p.id);
  }

  std::string subgroup_rows;
  std::vector<std::vector<fs::path>> subgroup_pictures(study.subgroups.size());  // reused by comparisons
  for (std::size_t g = 0; g < study.subgroups.size(); ++g) {
    const Subgroup& sg = study.subgroups[g];
    const fs::path dir = out / "subgroups" / sg.name;
    std::string ids;
    for (std::size_t i : members[g]) ids += (ids.empty() ? "" : ",") + study.participants[i].id;
    heatmap::SetWriteOptions wo;
    wo.color = study.pipeline.color;
    wo.emissive = true;
    // The PNGs show the mean per member: the sum's top is the shared mean top times the members.
    wo.top = top_mean * static_cast<double>(std::max<std::size_t>(1, members[g].size()));
    wo.metadata = {{"units", "seconds of attention per texel, summed over the subgroup's members"},
                   {"subgroup", sg.name},
                   {"filter", sg.filter.expression()},
                   {"members", std::to_string(members[g].size())},
                   {"viewers", ids},
                   {"study_hash", summary.study_hash},
                   {"version", REGARD_VERSION}};
    REGARD_RETURN_IF_ERROR(heatmap::WriteAttentionSet(sums[g], coverage, dir, wo));
    std::vector<scene::TextureOverlay> overlays;
    for (std::size_t t = 0; t < T; ++t) {
      REGARD_ASSIGN_OR_RETURN(std::string png,
                              ReadWholeFile(dir / (SafeFileName(empty.names[t]) + ".emissive.png")));
      overlays.push_back(
          {targets.targets[t].nodes, {png.begin(), png.end()}, "attention " + empty.names[t], bo.uv_set});
    }
    REGARD_RETURN_IF_ERROR(
        scene::WriteSceneWithOverlays(scene, overlays, (dir / "scene_attention.glb").string()));
    // Pictures of the mean per member, on the shared scale.
    REGARD_ASSIGN_OR_RETURN(subgroup_pictures[g], renders.Write(means[g], top_mean, false, dir / "renders"));
    const std::vector<fs::path>& pictures = subgroup_pictures[g];
    views.push_back(
        {{"key", "subgroup:" + sg.name},
         {"kind", "subgroup"},
         {"label", sg.name + " (" + std::to_string(members[g].size()) + " viewers)"},
         {"glb", "subgroups/" + sg.name + "/scene_attention.glb"},
         {"page", "subgroups/" + sg.name + "/viewer.html"},
         {"top", Number(top_mean)},
         {"units", "seconds of attention per texel, mean per viewer (one scale for every subgroup)"},
         {"units_short", "s"},
         {"signed", false}});
    subgroup_rows +=
        "<tr><td>" + Escape(sg.name) + "</td><td>" + Escape(sg.filter.expression()) + "</td><td>" +
        std::to_string(members[g].size()) + "</td><td><a href=\"subgroups/" + Escape(sg.name) +
        "/scene_attention.glb\">scene_attention.glb</a></td><td>" +
        renders.Figures(
            {pictures.begin(), pictures.begin() + std::min<std::ptrdiff_t>(1, std::ssize(pictures))}, 320) +
        "</td></tr>";
  }

  // Tables: per participant, per participant × object × measure, per subgroup × object × measure.
  std::set<std::string> attribute_names;
  for (const Participant& p : study.participants)
    for (const auto& [k, v] : p.attributes)
      if (k != "id") attribute_names.insert(k);
  std::string participants_csv = "participant";
  for (const std::string& a : attribute_names) participants_csv += "," + Csv(a);
  participants_csv += ",status,samples,duration_s,fixations,located,on_object,objects,error\n";
  for (std::size_t i = 0; i < N; ++i) {
    const Participant& p = study.participants[i];
    const ParticipantOutcome& o = summary.participants[i];
    participants_csv += Csv(p.id);
    for (const std::string& a : attribute_names) {
      const auto it = p.attributes.find(a);
      participants_csv += "," + (it == p.attributes.end() ? std::string("NA") : Csv(it->second.text));
    }
    participants_csv += "," + std::string(o.status.ok() ? "ok" : "failed") + "," +
                        Csv(static_cast<double>(o.samples)) + "," + Csv(o.duration_s) + "," +
                        Csv(static_cast<double>(o.fixations)) + "," + Csv(static_cast<double>(o.located)) +
                        "," + Csv(static_cast<double>(o.on_object)) + "," +
                        Csv(static_cast<double>(measures[i].size())) + "," +
                        Csv(o.status.ok() ? "" : o.status.message()) + "\n";
  }
  std::string objects_csv = "participant,object,measure,value\n";
  for (const ObjectRow& r : object_rows)
    for (const auto& [k, v] : MeasureList(r.m))
      objects_csv += Csv(r.participant) + "," + Csv(r.object) + "," + k + "," + Csv(v) + "\n";
  // Over a subgroup's members, objects a member never looked at count as 0 s, 0 fixations, share 0
  // (times to first fixation only over those who did).
  std::set<std::string> objects;
  for (const auto& m : measures)
    for (const auto& [name, x] : m) objects.insert(name);
  std::string subgroup_csv = "subgroup,object,measure,n,mean,sd\n";
  for (std::size_t g = 0; g < study.subgroups.size(); ++g)
    for (const std::string& obj : objects) {
      std::map<std::string, std::vector<double>> values;
      for (std::size_t i : members[g]) {
        const auto it = measures[i].find(obj);
        const ObjectMeasures m = it == measures[i].end() ? ObjectMeasures{} : it->second;
        for (const auto& [k, v] : MeasureList(m))
          if (std::isfinite(v)) values[k].push_back(v);
      }
      std::map<std::string, double> means_of;
      for (const auto& [k, zero] : MeasureList(ObjectMeasures{})) {
        const std::vector<double>& v = values[k];
        const double n = static_cast<double>(v.size());
        const double mean = v.empty() ? kNaN : std::accumulate(v.begin(), v.end(), 0.0) / n;
        means_of[k] = mean;
        double ss = 0;
        for (double x : v) ss += (x - mean) * (x - mean);
        subgroup_csv += Csv(study.subgroups[g].name) + "," + Csv(obj) + "," + k + "," + Csv(n) + "," +
                        Csv(mean) + "," + Csv(v.size() > 1 ? std::sqrt(ss / (n - 1)) : kNaN) + "\n";
      }
      std::size_t lookers = 0;
      for (std::size_t i : members[g]) lookers += measures[i].count(obj) && measures[i].at(obj).dwell_s > 0;
      if (lookers == 0) continue;
      view_stats["subgroup:" + study.subgroups[g].name][obj] = json::array(
          {json::array({"dwell time, mean per viewer", Number(means_of["dwell_s"]), 2, "s"}),
           json::array({"fixations, mean per viewer", Number(means_of["fixations"]), 1, ""}),
           json::array(
               {"first fixation after (those who looked)", Number(means_of["time_to_first_s"]), 2, "s"}),
           json::array({"share of dwell, mean", Number(100 * means_of["share"]), 1, "%"}),
           json::array({"viewers who looked", lookers, 0, "of " + std::to_string(members[g].size())})});
    }

  // Comparisons: per target and over the whole scene, the similarity of the two subgroups' mean
  // maps, and a permutation test of their Jensen–Shannon divergence over viewers.
  std::vector<double> texel_area(T);
  for (std::size_t t = 0; t < T; ++t)
    texel_area[t] = heatmap::TexelArea(scene.meshes[static_cast<std::size_t>(targets.targets[t].mesh)],
                                       empty.textures[t].resolution(), bo.uv_set);
  const Sparse sparse = MakeSparse(maps, T, texel_area);
  std::string similarity_csv = "comparison,a,b,object,measure,value\n";
  json comparisons = json::array();
  std::string comparison_rows;
  for (const Comparison& cmp : study.comparisons) {
    const Subgroup &A = study.subgroups[cmp.a], &B = study.subgroups[cmp.b];
    const std::string name = A.name + "-vs-" + B.name;
    const fs::path dir = out / "comparisons" / name;
    std::error_code ec;
    fs::create_directories(dir, ec);
    const std::vector<std::size_t>&a = members[cmp.a], &b = members[cmp.b];
    std::vector<std::size_t> both = a;
    both.insert(both.end(), b.begin(), b.end());
    std::sort(both.begin(), both.end());
    const bool disjoint = std::adjacent_find(both.begin(), both.end()) == both.end();
    const bool testable = disjoint && !a.empty() && !b.empty() && study.permutations > 0;
    // Observed statistics, then the permutations (one shuffle serves every target).
    std::vector<std::size_t> rows;  // targets someone in either subgroup attended, then the scene
    for (std::size_t t = 0; t < T; ++t)
      if (!sparse.texels[t].empty()) rows.push_back(t);
    rows.push_back(kObjects);
    rows.push_back(kScene);
    std::vector<double> observed(rows.size()), exceed(rows.size(), 0);
    for (std::size_t r = 0; r < rows.size(); ++r)
      observed[r] = JensenShannon(MeanOf(sparse, a, rows[r]), MeanOf(sparse, b, rows[r]));
    // p = (1 + shuffles at least as different) / (1 + shuffles); where there are no more distinct
    // splits of the viewers than shuffles asked for, every split once instead: p = (splits at least
    // as different, the observed one included) / splits, exact.
    double p_add = 1, p_den = 1.0 + study.permutations, splits = 1;
    for (std::size_t k = 0; k < a.size(); ++k)
      splits = splits * static_cast<double>(both.size() - k) / static_cast<double>(k + 1);
    const bool exact = testable && splits <= study.permutations;
    if (testable) {
      auto tally = [&](const std::vector<std::size_t>& pa, const std::vector<std::size_t>& pb) {
        for (std::size_t r = 0; r < rows.size(); ++r) {
          const double js = JensenShannon(MeanOf(sparse, pa, rows[r]), MeanOf(sparse, pb, rows[r]));
          // A split that leaves one side without attention here is counted as at least as
          // different as observed (conservative: JS is undefined for an empty map).
          exceed[r] += !std::isfinite(js) || js >= observed[r] - 1e-12;
        }
      };
      std::vector<std::size_t> pa, pb;
      if (exact) {
        std::vector<char> pick(both.size(), 0);
        std::fill(pick.begin(), pick.begin() + static_cast<long>(a.size()), 1);
        do {  // every subset of |a| viewers, once
          pa.clear(), pb.clear();
          for (std::size_t i = 0; i < both.size(); ++i) (pick[i] ? pa : pb).push_back(both[i]);
          tally(pa, pb);
        } while (std::prev_permutation(pick.begin(), pick.end()));
        p_add = 0, p_den = splits;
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
    }
    auto p_of = [&](std::size_t r) {
      return testable && std::isfinite(observed[r]) ? (p_add + exceed[r]) / p_den : kNaN;
    };
    // The largest |mean a − mean b| over the compared targets: full colour in every difference map.
    double diff_top = 0;
    for (std::size_t t : rows) {
      if (t == kScene || t == kObjects) continue;
      const int res = empty.textures[t].resolution();
      for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x)
          diff_top = std::max(
              diff_top, std::abs(means[cmp.a].textures[t].At(x, y) - means[cmp.b].textures[t].At(x, y)));
    }
    std::string table;
    json jrows = json::array();
    heatmap::AttentionSet diff_set = empty;  // mean a − mean b per compared target
    std::vector<scene::TextureOverlay> diff_overlays;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::size_t t = rows[r];
      const std::string object = t == kScene ? "scene" : t == kObjects ? "objects" : empty.names[t];
      Similarity s;
      if (t == kScene || t == kObjects) {
        s = CompareMaps(MeanOf(sparse, a, t), MeanOf(sparse, b, t));
      } else {
        s = CompareMaps(DenseMean(a, maps, t, coverage[t]), DenseMean(b, maps, t, coverage[t]));
      }
      const double p = p_of(r);
      for (const auto& [k, v] : std::vector<std::pair<std::string, double>>{{"cc", s.cc},
                                                                            {"sim", s.sim},
                                                                            {"kl_ab", s.kl_ab},
                                                                            {"kl_ba", s.kl_ba},
                                                                            {"js", s.js},
                                                                            {"p_js", p}})
        similarity_csv += Csv(name) + "," + Csv(A.name) + "," + Csv(B.name) + "," + Csv(object) + "," + k +
                          "," + Csv(v) + "\n";
      jrows.push_back({{"object", object},
                       {"cc", Number(s.cc)},
                       {"sim", Number(s.sim)},
                       {"kl_ab", Number(s.kl_ab)},
                       {"kl_ba", Number(s.kl_ba)},
                       {"js", Number(s.js)},
                       {"p_js", Number(p)}});
      std::string images;
      if (t != kScene && t != kObjects) {
        // The difference of the means, raw.
        heatmap::AttentionTexture diff(empty.textures[t].resolution());
        const int res = diff.resolution();
        for (int y = 0; y < res; ++y)
          for (int x = 0; x < res; ++x)
            if (const double v = means[cmp.a].textures[t].At(x, y) - means[cmp.b].textures[t].At(x, y);
                v != 0)
              diff.Add(x, y, v);
        REGARD_RETURN_IF_ERROR(heatmap::WriteAttentionExr(
            diff, (dir / (SafeFileName(object) + ".diff.exr")).string(),
            {{"units",
              "seconds of attention per texel per viewer: mean of " + A.name + " minus mean of " + B.name},
             {"target", object},
             {"study_hash", summary.study_hash},
             {"version", REGARD_VERSION}}));
        diff_set.textures[t] = diff;
        const fs::path diff_png = dir / (SafeFileName(object) + ".diff.png");
        REGARD_RETURN_IF_ERROR(heatmap::WriteDifferencePng(diff, diff_top, diff_png.string(), coverage[t]));
        const fs::path diff_emissive = dir / (SafeFileName(object) + ".diff.emissive.png");
        REGARD_RETURN_IF_ERROR(heatmap::WriteDifferencePng(diff, diff_top, diff_emissive.string(),
                                                           coverage[t], /*emissive=*/true));
        REGARD_ASSIGN_OR_RETURN(std::string diff_bytes, ReadWholeFile(diff_emissive));
        diff_overlays.push_back({targets.targets[t].nodes,
                                 {diff_bytes.begin(), diff_bytes.end()},
                                 "difference " + object,
                                 bo.uv_set});
        for (const fs::path& f : {out / "subgroups" / A.name / (SafeFileName(object) + ".png"),
                                  out / "subgroups" / B.name / (SafeFileName(object) + ".png"), diff_png}) {
          auto png = ReadWholeFile(f);
          images += "<td>" + (png.ok() ? PngImage(*png, f.filename().string(), 96) : std::string()) + "</td>";
        }
      } else {
        images = "<td></td><td></td><td></td>";
      }
      table += "<tr><td>" + Escape(object) + "</td>" + images + "<td>" + Cell(s.cc) + "</td><td>" +
               Cell(s.sim) + "</td><td>" + Cell(s.kl_ab) + "</td><td>" + Cell(s.kl_ba) + "</td><td>" +
               Cell(s.js) + "</td><td>" + Cell(p, 3) + "</td></tr>";
    }
    std::string note =
        exact ? "Exact permutation test: all " + Cell(splits, 0) + " splits of the " +
                    std::to_string(both.size()) +
                    " viewers between the subgroups; p is the share of splits whose JS is at least the "
                    "observed one."
        : testable
            ? std::to_string(study.permutations) + " random splits of the " + std::to_string(both.size()) +
                  " viewers between the subgroups (seed " + std::to_string(study.seed) +
                  "); p = (1 + splits whose JS is at least the observed one) / (1 + splits)."
            : std::string(disjoint
                              ? "No permutation test (a subgroup is empty, or statistics.permutations is 0)."
                              : "No permutation test: the subgroups share members.");
    REGARD_RETURN_IF_ERROR(
        scene::WriteSceneWithOverlays(scene, diff_overlays, (dir / "scene_difference.glb").string()));
    if (diff_top > 0)
      views.push_back({{"key", "difference:" + name},
                       {"kind", "difference"},
                       {"label", A.name + " − " + B.name},
                       {"glb", "comparisons/" + name + "/scene_difference.glb"},
                       {"page", "comparisons/" + name + "/viewer.html"},
                       {"top", Number(diff_top)},
                       {"units", "seconds per texel and viewer: red where " + A.name +
                                     " looked more, blue where " + B.name + " did"},
                       {"units_short", "s"},
                       {"signed", true},
                       {"stats_from", {"subgroup:" + A.name, "subgroup:" + B.name}}});
    // The same views of both subgroups and of their difference.
    std::string pictures_html;
    if (diff_top > 0) {
      // The subgroups' pictures (same cameras, same scale) as their own folders hold them.
      const std::vector<fs::path>&pa = subgroup_pictures[cmp.a], &pb = subgroup_pictures[cmp.b];
      REGARD_ASSIGN_OR_RETURN(std::vector<fs::path> pd,
                              renders.Write(diff_set, diff_top, true, dir / "renders"));
      for (std::size_t k = 0; k < pd.size() && k < pa.size() && k < pb.size(); ++k)
        pictures_html += "<tr><td>" + renders.Figures({pa[k]}, 320, k) + "</td><td>" +
                         renders.Figures({pb[k]}, 320, k) + "</td><td>" + renders.Figures({pd[k]}, 320, k) +
                         "</td></tr>";
      if (!pictures_html.empty())
        pictures_html = "<h2>The scene</h2><table><tr><th>" + Escape(A.name) + "</th><th>" + Escape(B.name) +
                        "</th><th>" + Escape(A.name) + " − " + Escape(B.name) + "</th></tr>" + pictures_html +
                        "</table>";
    }
    const std::string body =
        "<h1>" + Escape(A.name) + " vs " + Escape(B.name) + "</h1><p>" + Escape(A.name) + ": " +
        Escape(A.filter.expression()) + " (" + std::to_string(a.size()) + " viewers); " + Escape(B.name) +
        ": " + Escape(B.filter.expression()) + " (" + std::to_string(b.size()) +
        " viewers).</p><p class=\"note\">" + Escape(note) +
        " Maps: the mean per viewer, one colour scale for all subgroups; the difference in red where " +
        Escape(A.name) + " looked more, blue where " + Escape(B.name) +
        " did (full colour: " + Cell(diff_top, 4) +
        " s per texel and viewer).</p>"
        "<table><tr><th>target</th><th>" +
        Escape(A.name) + "</th><th>" + Escape(B.name) + "</th><th>" + Escape(A.name) + " − " +
        Escape(B.name) +
        "</th><th>CC</th><th>SIM</th><th>KL(a‖b)</th><th>KL(b‖a)</th><th>JS</th><th>p(JS)</th></tr>" + table +
        "</table>" + pictures_html + renders_note +
        (diff_top > 0 ? viewer_frame("viewer.html") : std::string());
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(dir / "report.html", Page("regard: " + name, body)));
    comparisons.push_back({{"comparison", name},
                           {"a", A.name},
                           {"b", B.name},
                           {"viewers_a", a.size()},
                           {"viewers_b", b.size()},
                           {"permutations", testable ? (exact ? splits : study.permutations) : 0},
                           {"exact", exact},
                           {"objects", jrows}});
    const std::size_t ro = rows.size() - 2, rs = rows.size() - 1;
    comparison_rows += "<tr><td><a href=\"comparisons/" + Escape(name) + "/report.html\">" + Escape(A.name) +
                       " vs " + Escape(B.name) + "</a></td><td>" + Cell(observed[ro]) + "</td><td>" +
                       Cell(p_of(ro)) + "</td><td>" + Cell(observed[rs]) + "</td><td>" + Cell(p_of(rs)) +
                       "</td></tr>";
  }
  const fs::path tables = out / "tables";
  std::error_code ec;
  fs::create_directories(tables, ec);
  if (ec) return IoError(tables.string() + ": cannot create the folder: " + ec.message());
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "participants.csv", participants_csv));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "objects.csv", objects_csv));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "subgroup_objects.csv", subgroup_csv));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "similarity.csv", similarity_csv));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "provenance.json", provenance.dump(2)));

  // The index page and run.json.
  std::string body = "<h1>Study " + Escape(study.name) + "</h1><p>" + std::to_string(ok.size()) + " of " +
                     std::to_string(N) + " participants done. Scene: " + Escape(study.scene) + ".</p>";
  if (!scene_warnings.empty()) {
    body += "<p class=\"note\">The scene:";
    for (const std::string& w : scene_warnings) body += "<br>" + Escape(w);
    body += "</p>";
  }
  body +=
      "<h2>Participants</h2><table><tr><th>participant</th><th>attributes</th><th>recording</"
      "th><th>fixations</th><th>on "
      "an object</th><th>objects</th></tr>" +
      index_rows + "</table>";
  body +=
      "<h2>Subgroups</h2><table><tr><th>subgroup</th><th>filter</th><th>viewers</th><th>heat-mapped "
      "scene</th><th>mean per viewer</th></tr>" +
      subgroup_rows + "</table>" + renders_note;
  if (!comparison_rows.empty())
    body +=
        "<h2>Comparisons</h2><p class=\"note\">JS between the subgroups' mean attention: over the objects "
        "(each "
        "target's total: where in the scene) and over every texel (where on each object), with permutation "
        "p-values."
        "</p><table><tr><th>comparison</th><th>JS objects</th><th>p</th><th>JS texels</th><th>p</th></tr>" +
        comparison_rows + "</table>";
  body +=
      "<h2>Tables</h2><p><a href=\"tables/participants.csv\">participants.csv</a>, <a "
      "href=\"tables/objects.csv\">objects.csv</a>, "
      "<a href=\"tables/subgroup_objects.csv\">subgroup_objects.csv</a>, <a "
      "href=\"tables/similarity.csv\">similarity.csv</a> "
      "(long format: read.csv or pandas.read_csv).</p><p class=\"note\">regard " REGARD_VERSION
      ", study file " +
      Escape(study.path) + " (" + summary.study_hash + ").</p>";
  json run = {{"provenance", provenance},
              {"participants", json::array()},
              {"comparisons", comparisons},
              {"scene_warnings", scene_warnings}};
  for (const ParticipantOutcome& o : summary.participants)
    run["participants"].push_back({{"id", o.id},
                                   {"status", o.status.ok() ? "ok" : "failed"},
                                   {"error", o.status.ok() ? "" : o.status.message()},
                                   {"samples", o.samples},
                                   {"fixations", o.fixations},
                                   {"on_object", o.on_object}});
  // The web viewer: subgroups first, then differences, then participants.
  std::stable_sort(views.begin(), views.end(), [](const json& a, const json& b) {
    auto rank = [](const json& v) {
      const std::string k = v["kind"];
      return k == "subgroup" ? 0 : k == "difference" ? 1 : 2;
    };
    return rank(a) < rank(b);
  });
  for (json& v : views) v["stats"] = view_stats.count(v["key"]) ? view_stats[v["key"]] : json::object();
  auto css = [](const std::string& map) {
    json stops = json::array();
    auto colours = heatmap::ColormapColours(map, 16);
    if (!colours.ok()) return stops;
    for (const auto& c : *colours) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "#%02x%02x%02x", c[0], c[1], c[2]);
      stops.push_back(hex);
    }
    return stops;
  };
  run["viewer"] = {
      {"colormap", css(study.pipeline.color.colormap)}, {"diverging", css("coolwarm")}, {"views", views}};
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(out / "run.json", run.dump(2)));
  const Status viewer = viewer_script.ok() ? WriteViewer(out) : viewer_script.status();
  body += viewer.ok() ? "<h2>In 3D</h2><p><a href=\"viewer.html\">Open the web viewer</a>: every subgroup, "
                        "difference and participant on the heat-mapped scene, in any browser.</p>"
                      : "<p class=\"note\">No web viewer: " + Escape(viewer.message()) + ".</p>";
  return WriteFileAtomically(out / "index.html", Page("regard: " + study.name, body));
}

}  // namespace regard::studies::internal
