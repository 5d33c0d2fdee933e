// WriteSummaryPages: the study's pages, heat-mapped scenes, renders, run.json and web viewer, from
// its figures (summary.h).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "regard/core/files.h"
#include "regard/heatmap/export.h"
#include "regard/heatmap/render.h"
#include "regard/scene/write.h"
#include "regard/studies/viewer.h"
#include "report.h"
#include "summary.h"

namespace regard::studies::internal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Of a page's data files (label, path relative to the page's folder `dir`), those that exist.
std::vector<std::pair<std::string, std::string>> Present(
    const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& f : files)
    if (std::error_code ec; fs::exists(dir / f.second, ec)) out.push_back(f);
  return out;
}

// "age 60, group expert": a participant's attributes as a line.
std::string AttributesText(const studies::Participant& p) {
  std::string attrs;
  for (const auto& [k, v] : p.attributes)
    if (k != "id") attrs += (attrs.empty() ? "" : ", ") + k + " " + v.text;
  return attrs;
}

// A reviewer render and its caption on a page.
struct Picture {
  fs::path file;
  std::string caption;
};

// |v| of every texel of a signed set (a difference): where two maps differ, by how much.
heatmap::AttentionSet Magnitude(const heatmap::AttentionSet& d) {
  heatmap::AttentionSet m = d;
  for (heatmap::AttentionTexture& t : m.textures)
    for (int y = 0; y < t.resolution(); ++y)
      for (int x = 0; x < t.resolution(); ++x)
        if (const double v = t.At(x, y); v < 0) t.Add(x, y, -2 * v);
  return m;
}

// Reviewer renders where OpenGL is available. Every page's scene picture is taken from one camera,
// chosen from everyone's attention, so that any two maps' pictures show the same view; its
// close-ups are of the targets that page's own map holds the most of (a participant's, a
// subgroup's, or where a comparison's subgroups differ most).
class Renders {
 public:
  Renders(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets,
          const heatmap::AttentionSet& everyone, const std::vector<std::vector<std::uint8_t>>& coverage)
      : scene_(scene), targets_(targets), coverage_(coverage), close_ups_(study.render_targets) {
    if (!study.renders) {
      why_ = "off (outputs.renders: false)";
      return;
    }
    heatmap::RenderOptions o;
    o.width = study.render_width, o.height = study.render_height;
    o.color = study.pipeline.color;
    o.uv_set = study.pipeline.bake.uv_set;
    o.scene_colors = study.render_scene_colors;
    color_ = o.color, opacity_ = o.opacity, uv_set_ = o.uv_set;
    aspect_ = static_cast<double>(o.width) / o.height;
    auto r = heatmap::Renderer::Create(scene, targets, o);
    if (!r.ok()) {
      why_ = r.status().message();
      return;
    }
    renderer_ = std::move(*r);
    rest_ = scene::RestState(scene);
    // The colour bars need a font: without one the pictures go without them, and the pages say so.
    heatmap::RenderImage probe;
    probe.width = o.width, probe.height = o.height;
    probe.rgba.assign(static_cast<std::size_t>(o.width) * o.height * 4, 255);
    heatmap::ColorBar bar;
    bar.colormap = o.color.colormap, bar.top = 1, bar.caption = "attention, s per texel";
    if (Status b = heatmap::DrawColorBar(bar, &probe); !b.ok())
      bars_why_ = "no colour bars (" + b.message() + ")";
    // AutoCameras' first camera frames the whole attended scene (there is one whenever any is).
    const std::vector<heatmap::Camera> whole =
        heatmap::AutoCameras(scene, targets, rest_, &everyone, aspect_, 0, uv_set_);
    if (!whole.empty()) scene_camera_ = whole.front();
  }
  const std::string& why() const { return why_; }            // why there are none ("" where there are)
  const std::string& bars_why() const { return bars_why_; }  // why they have no colour bars

  // The cameras of a page whose map (for a difference: its Magnitude) is `set`: the shared scene
  // view, then the close-ups of the outputs.render_targets targets it holds the most of.
  std::vector<heatmap::Camera> CamerasFor(const heatmap::AttentionSet& set) const {
    std::vector<heatmap::Camera> cameras;
    if (!renderer_) return cameras;
    if (scene_camera_) cameras.push_back(*scene_camera_);
    const std::vector<heatmap::Camera> own =
        heatmap::AutoCameras(scene_, targets_, rest_, &set, aspect_, close_ups_, uv_set_);
    if (!own.empty()) cameras.insert(cameras.end(), own.begin() + 1, own.end());  // after its scene view
    return cameras;
  }

  // `set` (or a signed difference) from each camera into dir/<camera>.png (.diff.png), each with a
  // colour bar captioned `caption`; top as the Renderer's (≤ 0: the set's own). The pictures,
  // captioned with the cameras' names; none where renders are off.
  Result<std::vector<Picture>> Write(const heatmap::AttentionSet& set, double top, bool difference,
                                     const std::string& caption, const std::vector<heatmap::Camera>& cameras,
                                     const fs::path& dir) {
    std::vector<Picture> pictures;
    if (!renderer_ || cameras.empty()) return pictures;
    if (!difference && !(top > 0)) top = heatmap::TopValue(set, color_);
    REGARD_RETURN_IF_ERROR(difference ? renderer_->SetDifference(set, top, coverage_)
                                      : renderer_->SetAttention(&set, top, coverage_));
    heatmap::ColorBar bar;
    bar.colormap = color_.colormap, bar.difference = difference, bar.top = top, bar.caption = caption;
    bar.opacity = opacity_;
    std::error_code ec;
    fs::create_directories(dir, ec);
    for (const heatmap::Camera& c : cameras) {
      REGARD_ASSIGN_OR_RETURN(heatmap::RenderImage image, renderer_->Render(c, rest_));
      if (top > 0 && bars_why_.empty()) REGARD_RETURN_IF_ERROR(heatmap::DrawColorBar(bar, &image));
      pictures.push_back({dir / (SafeFileName(c.name) + (difference ? ".diff.png" : ".png")), c.name});
      REGARD_RETURN_IF_ERROR(heatmap::WriteRenderPng(image, pictures.back().file.string()));
    }
    return pictures;
  }

  // The pictures as figures for a page, each `width` pixels wide, with their captions.
  static std::string Figures(const std::vector<Picture>& pictures, int width) {
    std::string html;
    for (const Picture& p : pictures) {
      auto png = ReadWholeFile(p.file);
      if (!png.ok()) continue;
      html += "<figure>" + PngImage(*png, p.caption, width, false) + "<figcaption>" + Escape(p.caption) +
              "</figcaption></figure>";
    }
    return html;
  }

 private:
  const scene::Scene& scene_;
  const scene::TargetSet& targets_;
  const std::vector<std::vector<std::uint8_t>>& coverage_;
  int close_ups_ = 0, uv_set_ = 0;
  double aspect_ = 1, opacity_ = 0;
  heatmap::ColorOptions color_;
  std::unique_ptr<heatmap::Renderer> renderer_;
  std::optional<heatmap::Camera> scene_camera_;
  scene::SceneState rest_;
  std::string why_, bars_why_;
};

// The writers, in the order they run: each participant's, each subgroup's and each comparison's
// files, then the index, run.json and the viewer. What later steps need of earlier ones (the index's
// rows, the viewer's views, the subgroups' pictures for the comparisons) they keep here.
class Pages {
 public:
  Pages(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets, const StudySummary& f,
        const RunSummary& summary, const std::vector<ParticipantInput>& in, const fs::path& out)
      : study_(study),
        scene_(scene),
        targets_(targets),
        f_(f),
        summary_(summary),
        in_(in),
        out_(out),
        provenance_(Provenance(study, summary)),
        renders_(study, scene, targets, SumOf(f.ok, f.maps, f.empty), f.coverage),
        viewer_script_(FindViewerScript()) {
    const std::string why = !renders_.why().empty() ? renders_.why() : renders_.bars_why();
    if (!why.empty()) renders_note_ = "<p class=\"note\">Reviewer renders: " + Escape(why) + ".</p>";
  }

  // A participant's files in two parts: what needs no OpenGL (participant.json, the emissive
  // layers and scene_attention.glb, the page's figures), side by side for several participants;
  // then, one at a time on the renderer's thread, its renders, report.html and its rows of the
  // index and the viewer.
  struct ParticipantPart {
    std::string body;  // the page so far
    heatmap::AttentionSet own;
    json view, stats;
  };
  Status ParticipantFiles(std::size_t i, ParticipantPart* part) const;
  Status ParticipantPage(std::size_t i, ParticipantPart* part);
  Status Subgroup(std::size_t g);
  Status Comparison(const ComparisonFigures& c);
  Result<std::string> ComparisonPictures(const ComparisonFigures& c, const fs::path& dir);
  Status IndexAndViewer();

 private:
  // The viewer's frame on a page, where the viewer can be written.
  std::string ViewerFrame(const std::string& page) const {
    return viewer_script_.ok()
               ? "<h2>In 3D</h2><iframe src=\"" + page +
                     "\" style=\"width:100%;height:560px;border:1px solid #ddd\"></iframe><p><a "
                     "href=\"" +
                     page + "\">Open the viewer on its own</a></p>"
               : std::string();
  }
  // The targets' emissive layers in `dir` (those of `which`) as the overlays of a scene GLB.
  Result<std::vector<scene::TextureOverlay>> Overlays(const fs::path& dir, const std::string& suffix,
                                                      const std::string& label,
                                                      const std::vector<std::size_t>& which) const {
    return heatmap::ReadOverlays(targets_, which, dir, suffix, label, study_.pipeline.bake.uv_set);
  }
  std::string ParticipantBody(std::size_t i, const json& report) const;
  Status ParticipantScene(std::size_t i, const fs::path& dir, ParticipantPart* part) const;

  const Study& study_;
  const scene::Scene& scene_;
  const scene::TargetSet& targets_;
  const StudySummary& f_;
  const RunSummary& summary_;
  const std::vector<ParticipantInput>& in_;
  const fs::path out_;
  const json provenance_;
  Renders renders_;
  const Result<std::string> viewer_script_;
  std::string renders_note_;
  // The web viewer's views (run.json's "viewer" section; see viewer.h), and per view key, per
  // object, the figures it shows: [[label, value, digits, unit]].
  json views_ = json::array();
  std::map<std::string, json> view_stats_;
  json comparisons_ = json::array();  // run.json's "comparisons"
  std::string index_rows_, subgroup_rows_, comparison_rows_;
};

// participant.json, the participant's heat-mapped scene and the page's figures (no OpenGL).
Status Pages::ParticipantFiles(std::size_t i, ParticipantPart* part) const {
  const studies::Participant& p = study_.participants[i];
  const ParticipantOutcome& o = summary_.participants[i];
  if (!o.status.ok()) return OkStatus();
  const ParticipantFigures& pf = f_.participants[i];
  json objects = json::array();
  for (const auto& [name, m] : pf.by_dwell) {
    json jo = {{"object", name}};
    for (const auto& [k, v] : MeasureList(m)) jo[k] = Number(v);
    objects.push_back(jo);
  }
  json attributes = json::object();
  for (const auto& [k, v] : p.attributes)
    if (k != "id") attributes[k] = v.number ? json(*v.number) : json(v.text);
  const json report = {{"participant", p.id},
                       {"attributes", attributes},
                       {"provenance", provenance_},
                       {"recording", in_[i].quality ? *in_[i].quality : json(nullptr)},
                       {"calibration", in_[i].calibration ? *in_[i].calibration : json(nullptr)},
                       {"fixations",
                        {{"count", pf.fixation_ms.size()},
                         {"mean_ms", Number(pf.mean_ms)},
                         {"median_ms", Number(pf.median_ms)},
                         {"located", o.located},
                         {"on_object", o.on_object},
                         {"back_face", o.back_face}}},
                       {"objects", objects}};
  const fs::path dir = out_ / "participants" / p.id;
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(dir / "participant.json", report.dump(2)));
  part->body = "<h1>Participant " + Escape(p.id) + "</h1><p>" + Escape(AttributesText(p)) + "</p>" +
               ParticipantBody(i, report);
  part->own = SumOf({i}, f_.maps, f_.empty);
  return ParticipantScene(i, dir, part);
}

// The participant's renders, report.html and rows of the index and the viewer, in order.
Status Pages::ParticipantPage(std::size_t i, ParticipantPart* part) {
  const studies::Participant& p = study_.participants[i];
  const ParticipantOutcome& o = summary_.participants[i];
  const std::string attrs = AttributesText(p);
  if (!o.status.ok()) {
    index_rows_ += "<tr><td>" + Escape(p.id) + "</td><td>" + Escape(attrs) +
                   "</td><td class=\"bad\" colspan=\"4\">failed: " + Escape(o.status.message()) +
                   "</td></tr>";
    return OkStatus();
  }
  const ParticipantFigures& pf = f_.participants[i];
  const fs::path dir = out_ / "participants" / p.id;
  std::string& body = part->body;
  REGARD_ASSIGN_OR_RETURN(std::vector<Picture> pictures,
                          renders_.Write(part->own, 0, false, "attention, s per texel",
                                         renders_.CamerasFor(part->own), dir / "renders"));
  if (!pictures.empty())
    body += "</div><h2>The scene</h2><div class=\"maps\">" + Renders::Figures(pictures, 480);
  body += "</div>" + renders_note_ + ViewerFrame("viewer.html") +
          "<p class=\"note\">Colours: " + Escape(study_.pipeline.color.colormap) +
          ", this participant's own maximum at the top. regard " REGARD_VERSION ", study " +
          summary_.study_hash + ".</p>";
  const std::string nav = NavLinks("../../index.html", study_.name,
                                   Present(dir, {{"events.tsv", "events.tsv"},
                                                 {"por.tsv", "por.tsv"},
                                                 {"quality.json", "quality.json"},
                                                 {"participant.json", "participant.json"},
                                                 {"attention textures (EXR, PNG)", "attention/"},
                                                 {"scene_attention.glb", "scene_attention.glb"},
                                                 {"participants.csv", "../../tables/participants.csv"},
                                                 {"objects.csv", "../../tables/objects.csv"}}));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(
      dir / "report.html", Page("study: " + study_.name + " · participant " + p.id, body, nav)));
  index_rows_ += "<tr><td><a href=\"participants/" + Escape(p.id) + "/report.html\">" + Escape(p.id) +
                 "</a></td><td>" + Escape(attrs) + "</td><td>" + Cell(o.duration_s, 1) + " s</td><td>" +
                 std::to_string(pf.fixation_ms.size()) + "</td><td>" + std::to_string(o.on_object) +
                 "</td><td>" + std::to_string(pf.objects.size()) + "</td></tr>";
  view_stats_[part->view["key"].get<std::string>()] = std::move(part->stats);
  views_.push_back(std::move(part->view));
  part->own = {};
  return OkStatus();
}

// The participant's page from its recording's quality to its attended targets' textures (the
// scene's pictures and the viewer follow).
std::string Pages::ParticipantBody(std::size_t i, const json& report) const {
  const studies::Participant& p = study_.participants[i];
  const ParticipantOutcome& o = summary_.participants[i];
  const ParticipantFigures& pf = f_.participants[i];
  const fs::path dir = out_ / "participants" / p.id;
  const json& q = report["recording"];
  std::string body = "<h2>Recording and data quality</h2><table>";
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
  if (q.is_object() && q.contains("detector") && q["detector"].is_object()) {
    const json& d = q["detector"];
    std::string text = d.value("method", std::string());
    if (!d.value("preset", std::string()).empty()) text += ", preset " + d.value("preset", std::string());
    if (d.contains("options") && d["options"].is_object()) {
      std::string options;
      for (const auto& [key, value] : d["options"].items())
        if (value.is_string())
          options += (options.empty() ? "" : ", ") + key + " " + value.get<std::string>();
      if (!options.empty()) text += " (" + options + ")";
    }
    row("detector", text);
  }
  if (q.is_object() && q.contains("detector_warnings"))
    for (const json& w : q["detector_warnings"])
      if (w.is_string()) row("detector warning", w.get<std::string>());
  if (!p.calibration.empty()) row("calibration", p.calibration);
  if (p.analysis_start_s > 0 || p.analysis_end_s > 0)
    row("analysed", Cell(p.analysis_start_s, 1) + " s to " +
                        (p.analysis_end_s > 0 ? Cell(p.analysis_end_s, 1) + " s" : "the end"));
  body += "</table>";
  const json* cal = in_[i].calibration;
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
    for (const json& fj : (*cal)["fitted"]) fitted += (fitted.empty() ? "" : "; ") + fj.get<std::string>();
    for (const json& fj : (*cal)["frozen"]) frozen += (frozen.empty() ? "" : "; ") + fj.get<std::string>();
    body += "</table><p class=\"note\">Fitted: " + Escape(fitted) +
            (frozen.empty() ? "" : ". Held fixed: " + Escape(frozen)) + ". " +
            Escape(cal->value("ceres", std::string())) + "</p>";
  }
  body +=
      "<h2>Fixations</h2><p>" + std::to_string(pf.fixation_ms.size()) + " fixations, mean " +
      Cell(pf.mean_ms, 0) + " ms, median " + Cell(pf.median_ms, 0) + " ms; " + std::to_string(o.located) +
      " placed in the scene, " + std::to_string(o.on_object) + " on an object." +
      (o.back_face ? " " + std::to_string(o.back_face) +
                         " met a surface from behind and were not placed: the head inside an object, or a "
                         "model whose faces point the wrong way (docs/gaze.md)."
                   : std::string()) +
      "</p>" + Histogram(pf.fixation_ms, 50, "ms");
  std::vector<std::pair<std::string, double>> bars;
  std::vector<std::string> rows;
  for (const auto& [name, m] : pf.by_dwell)
    if (bars.size() < 20) bars.push_back({name, m.dwell_s}), rows.push_back(name);
  body += "<h2>Dwell time per object</h2>" + BarChart(bars, "s");
  body += "<h2>Timeline</h2><p class=\"note\">Fixations on the 20 objects looked at longest.</p>" +
          Timeline(*in_[i].events, pf.from, pf.analysed_s, rows);
  body +=
      "<h2>Objects</h2><table><tr><th>object</th><th>dwell s</th><th>fixations</th><th>first after "
      "s</th><th>first "
      "fixation s</th><th>revisits</th><th>share</th></tr>";
  for (const auto& [name, m] : pf.by_dwell)
    body += "<tr><td>" + Escape(name) + "</td><td>" + Cell(m.dwell_s, 2) + "</td><td>" +
            std::to_string(m.fixations) + "</td><td>" + Cell(m.time_to_first_s, 2) + "</td><td>" +
            Cell(m.first_fixation_s, 3) + "</td><td>" + std::to_string(std::max(0, m.visits - 1)) +
            "</td><td>" + Cell(100 * m.share, 1) + " %</td></tr>";
  body += "</table><h2>Attention on each attended target</h2><div class=\"maps\">";
  for (std::size_t t = 0; t < f_.empty.textures.size(); ++t) {
    if (f_.maps[i][t].empty()) continue;
    auto png = ReadWholeFile(dir / "attention" / (SafeFileName(f_.empty.names[t]) + ".png"));
    if (!png.ok()) continue;
    body += "<figure>" + PngImage(*png, f_.empty.names[t], 160) + "<figcaption>" + Escape(f_.empty.names[t]) +
            "</figcaption></figure>";
  }
  return body;
}

// The participant's heat-mapped scene: its attended targets' emissive layers, on its own scale,
// and its view in the web viewer.
Status Pages::ParticipantScene(std::size_t i, const fs::path& dir, ParticipantPart* part) const {
  const heatmap::AttentionSet& own = part->own;
  const studies::Participant& p = study_.participants[i];
  const double own_top = heatmap::TopValue(own, study_.pipeline.color);
  std::vector<std::size_t> attended;
  for (std::size_t t = 0; t < f_.empty.textures.size(); ++t) {
    if (f_.maps[i][t].empty()) continue;
    const fs::path file = dir / "attention" / (SafeFileName(f_.empty.names[t]) + ".emissive.png");
    REGARD_RETURN_IF_ERROR(heatmap::WriteEmissivePng(own.textures[t], own_top, study_.pipeline.color,
                                                     file.string(), f_.coverage[t]));
    attended.push_back(t);
  }
  REGARD_ASSIGN_OR_RETURN(auto overlays,
                          Overlays(dir / "attention", ".emissive.png", "attention ", attended));
  REGARD_RETURN_IF_ERROR(
      scene::WriteSceneWithOverlays(scene_, overlays, (dir / "scene_attention.glb").string()));
  const std::string key = "participant:" + p.id;
  part->view = json({{"key", key},
                     {"kind", "participant"},
                     {"label", p.id},
                     {"glb", "participants/" + p.id + "/scene_attention.glb"},
                     {"page", "participants/" + p.id + "/viewer.html"},
                     {"top", Number(own_top)},
                     {"units", "seconds of attention per texel, this participant's own maximum at the top"},
                     {"units_short", "s"},
                     {"signed", false}});
  json& st = part->stats = json::object();
  for (const auto& [name, m] : f_.participants[i].by_dwell)
    st[name] = json::array({json::array({"dwell time", Number(m.dwell_s), 2, "s"}),
                            json::array({"fixations", m.fixations, 0, ""}),
                            json::array({"first fixation after", Number(m.time_to_first_s), 2, "s"}),
                            json::array({"revisits", std::max(0, m.visits - 1), 0, ""}),
                            json::array({"share of dwell", Number(100 * m.share), 1, "%"})});
  return OkStatus();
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
      (c.diff_top > 0 ? ViewerFrame("viewer.html") : std::string());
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
                         const StudySummary& f, const RunSummary& summary,
                         const std::vector<ParticipantInput>& in, const fs::path& out, int jobs,
                         const PagesProgress& progress) {
  auto tell = [&](const std::string& step, const std::string& who, std::size_t done, std::size_t total) {
    if (progress) progress(step, who, done, total);
  };
  Pages pages(study, scene, targets, f, summary, in, out);
  const std::size_t n = study.participants.size(), G = study.subgroups.size(), C = f.comparisons.size();
  // The participants in batches of `jobs`: their files side by side, then their pages in order.
  const std::size_t batch = static_cast<std::size_t>(std::max(1, jobs));
  for (std::size_t first = 0; first < n; first += batch) {
    const std::size_t count = std::min(batch, n - first);
    std::vector<Pages::ParticipantPart> parts(count);
    std::vector<Status> done(count);
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t k; (k = next++) < count;) {
        try {
          done[k] = pages.ParticipantFiles(first + k, &parts[k]);
        } catch (const std::exception& e) {
          done[k] = Internal(std::string("unexpected error: ") + e.what());
        }
      }
    };
    std::vector<std::thread> threads;
    for (std::size_t t = 1; t < count; ++t) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = first + k;
      REGARD_RETURN_IF_ERROR(done[k]);
      REGARD_RETURN_IF_ERROR(pages.ParticipantPage(i, &parts[k]));
      if (summary.participants[i].status.ok()) tell("report", study.participants[i].id, i + 1, n);
    }
  }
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
