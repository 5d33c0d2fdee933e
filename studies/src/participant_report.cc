#include "participant_report.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "regard/core/files.h"
#include "regard/heatmap/export.h"
#include "regard/scene/write.h"
#include "regard/studies/stats.h"
#include "report.h"

namespace regard::studies::internal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// One participant's report, in the order its parts are written.
class ParticipantReport {
 public:
  ParticipantReport(const ReportContext& c, std::size_t i, const ParticipantOutcome& o,
                    const ParticipantInput& in)
      : c_(c),
        p_(c.study->participants[i]),
        o_(o),
        in_(in),
        dir_(c.out / "participants" / p_.id),
        maps_(c.basis->empty.textures.size()) {}

  Status Read() {
    REGARD_RETURN_IF_ERROR(ReadMaps(dir_ / "attention", c_.basis->empty, &maps_));
    pf_ = FiguresOf(p_, o_, in_);
    own_ = SumOf({0}, {maps_}, c_.basis->empty);
    return OkStatus();
  }
  Result<json> WriteJson();
  Status WriteScene();
  Status WritePage(const json& report, Renders* renders);
  const std::vector<fs::path>& written() const { return written_; }

 private:
  std::string Body(const json& report) const;

  const ReportContext& c_;
  const studies::Participant& p_;
  const ParticipantOutcome& o_;
  const ParticipantInput& in_;
  const fs::path dir_;
  Maps maps_;
  ParticipantFigures pf_;
  heatmap::AttentionSet own_;
  std::vector<fs::path> written_;
};

// participant.json: its attributes, provenance, recording quality, calibration, fixations, objects.
Result<json> ParticipantReport::WriteJson() {
  json objects = json::array();
  for (const auto& [name, m] : pf_.by_dwell) {
    json jo = {{"object", name}};
    for (const auto& [k, v] : MeasureList(m)) jo[k] = Number(v);
    objects.push_back(jo);
  }
  json attributes = json::object();
  for (const auto& [k, v] : p_.attributes)
    if (k != "id") attributes[k] = v.number ? json(*v.number) : json(v.text);
  json report = {{"participant", p_.id},
                 {"attributes", attributes},
                 {"provenance", Provenance(*c_.study, c_.study_hash)},
                 {"recording", in_.quality ? *in_.quality : json(nullptr)},
                 {"calibration", in_.calibration ? *in_.calibration : json(nullptr)},
                 {"fixations",
                  {{"count", pf_.fixation_ms.size()},
                   {"mean_ms", Number(pf_.mean_ms)},
                   {"median_ms", Number(pf_.median_ms)},
                   {"located", o_.located},
                   {"on_object", o_.on_object},
                   {"back_face", o_.back_face}}},
                 {"objects", objects}};
  written_.push_back(dir_ / "participant.json");
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(written_.back(), report.dump(2)));
  return report;
}

// The participant's heat-mapped scene: its attended targets' emissive layers, on its own scale.
Status ParticipantReport::WriteScene() {
  const Study& study = *c_.study;
  const double own_top = heatmap::TopValue(own_, study.pipeline.color);
  std::vector<std::size_t> attended;
  for (std::size_t t = 0; t < maps_.size(); ++t) {
    if (maps_[t].empty()) continue;
    written_.push_back(dir_ / "attention" / (SafeFileName(c_.basis->empty.names[t]) + ".emissive.png"));
    REGARD_RETURN_IF_ERROR(heatmap::WriteEmissivePng(own_.textures[t], own_top, study.pipeline.color,
                                                     written_.back().string(), c_.basis->coverage[t]));
    attended.push_back(t);
  }
  REGARD_ASSIGN_OR_RETURN(auto overlays,
                          heatmap::ReadOverlays(*c_.targets, attended, dir_ / "attention", ".emissive.png",
                                                "attention ", study.pipeline.bake.uv_set));
  written_.push_back(dir_ / "scene_attention.glb");
  return scene::WriteSceneWithOverlays(*c_.scene, overlays, written_.back().string());
}

// Its renders and report.html.
Status ParticipantReport::WritePage(const json& report, Renders* renders) {
  const Study& study = *c_.study;
  std::string body =
      "<h1>Participant " + Escape(p_.id) + "</h1><p>" + Escape(AttributesText(p_)) + "</p>" + Body(report);
  std::error_code ec;
  fs::remove_all(dir_ / "renders", ec);  // none left from an earlier run's other close-ups
  REGARD_ASSIGN_OR_RETURN(
      std::vector<Picture> pictures,
      renders->Write(own_, 0, false, "attention, s per texel", renders->CamerasFor(own_), dir_ / "renders"));
  for (const Picture& picture : pictures) written_.push_back(picture.file);
  if (!pictures.empty())
    body += "</div><h2>The scene</h2><div class=\"maps\">" + Renders::Figures(pictures, 480);
  body += "</div>" + renders->Note() + ViewerFrame(c_.viewer, "viewer.html") +
          "<p class=\"note\">Colours: " + Escape(study.pipeline.color.colormap) +
          ", this participant's own maximum at the top. regard " REGARD_VERSION ", study " + c_.study_hash +
          ".</p>";
  // Its own files as they are, then the study's tables, which the summary writes after the reports.
  std::vector<std::pair<std::string, std::string>> links =
      Present(dir_, {{"events.tsv", "events.tsv"},
                     {"por.tsv", "por.tsv"},
                     {"quality.json", "quality.json"},
                     {"participant.json", "participant.json"},
                     {"attention textures (EXR, PNG)", "attention/"},
                     {"scene_attention.glb", "scene_attention.glb"}});
  links.push_back({"participants.csv", "../../tables/participants.csv"});
  links.push_back({"objects.csv", "../../tables/objects.csv"});
  const std::string nav = NavLinks("../../index.html", study.name, links);
  written_.push_back(dir_ / "report.html");
  return WriteFileAtomically(written_.back(),
                             Page("study: " + study.name + " · participant " + p_.id, body, nav));
}

// The participant's page from its recording's quality to its attended targets' textures (the
// scene's pictures and the viewer follow).
std::string ParticipantReport::Body(const json& report) const {
  const studies::Participant& p = p_;
  const ParticipantOutcome& o = o_;
  const ParticipantFigures& pf = pf_;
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
  const json* cal = in_.calibration;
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
          Timeline(*in_.events, pf.from, pf.analysed_s, rows);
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
  for (std::size_t t = 0; t < c_.basis->empty.textures.size(); ++t) {
    if (maps_[t].empty()) continue;
    auto png = ReadWholeFile(dir_ / "attention" / (SafeFileName(c_.basis->empty.names[t]) + ".png"));
    if (!png.ok()) continue;
    body += "<figure>" + PngImage(*png, c_.basis->empty.names[t], 160) + "<figcaption>" +
            Escape(c_.basis->empty.names[t]) + "</figcaption></figure>";
  }
  return body;
}

}  // namespace

std::string ViewerFrame(bool viewer, const std::string& page) {
  return viewer ? "<h2>In 3D</h2><iframe src=\"" + page +
                      "\" style=\"width:100%;height:560px;border:1px solid #ddd\"></iframe><p><a href=\"" +
                      page + "\">Open the viewer on its own</a></p>"
                : std::string();
}

std::vector<std::pair<std::string, std::string>> Present(
    const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& f : files)
    if (std::error_code ec; fs::exists(dir / f.second, ec)) out.push_back(f);
  return out;
}

std::string AttributesText(const Participant& p) {
  std::string attrs;
  for (const auto& [k, v] : p.attributes)
    if (k != "id") attrs += (attrs.empty() ? "" : ", ") + k + " " + v.text;
  return attrs;
}

Result<std::vector<fs::path>> WriteParticipantReport(const ReportContext& c, std::size_t i,
                                                     const ParticipantOutcome& o, const ParticipantInput& in,
                                                     Renders* renders) {
  ParticipantReport r(c, i, o, in);
  REGARD_RETURN_IF_ERROR(r.Read());
  REGARD_ASSIGN_OR_RETURN(const json report, r.WriteJson());
  REGARD_RETURN_IF_ERROR(r.WriteScene());
  REGARD_RETURN_IF_ERROR(r.WritePage(report, renders));
  return r.written();
}

}  // namespace regard::studies::internal
