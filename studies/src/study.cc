#include "regard/studies/study.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "regard/core/files.h"
#include "regard/core/suggest.h"

namespace regard::studies {
namespace {

namespace fs = std::filesystem;

std::string Join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// A path from the study file, relative to its folder.
std::string Resolve(const std::string& dir, const std::string& p) {
  const fs::path path(p);
  return (path.is_absolute() ? path : fs::path(dir) / path).lexically_normal().string();
}

// Walks the YAML tree and collects every problem with its place.
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  void Error(const YAML::Node& at, const std::string& key, const std::string& what) {
    const YAML::Mark m = at.Mark();
    std::string where = file_;
    if (!m.is_null()) where += ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
    Add(m.is_null() ? 0 : m.line + 1, m.is_null() ? 0 : m.column + 1, where + ": " + key + ": " + what);
  }
  void ErrorAtLine(int line, const std::string& key, const std::string& what) {
    Add(line, 0, file_ + ":" + std::to_string(line) + ": " + key + ": " + what);
  }
  bool ok() const { return errors_.empty(); }
  // In the file's order (the parts are read in another), each once.
  std::vector<std::string> errors() const {
    std::vector<std::tuple<int, int, std::size_t, std::string>> sorted;
    for (std::size_t i = 0; i < errors_.size(); ++i)
      sorted.emplace_back(errors_[i].line, errors_[i].column, i, errors_[i].text);
    std::sort(sorted.begin(), sorted.end());
    std::vector<std::string> out;
    for (const auto& e : sorted) out.push_back(std::get<3>(e));
    return out;
  }

  // A map whose keys are among `allowed`; false (with an error) if it is not a map.
  bool Map(const YAML::Node& n, const std::string& key, const std::vector<std::string>& allowed) {
    if (!n.IsMap()) {
      Error(n, key, "expected a map of " + Join(allowed) + ", got " + Kind(n));
      return false;
    }
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
        Error(kv.first, Path(key, k),
              "unknown key (expected one of: " + Join(allowed) + ")" + DidYouMean(k, allowed));
    }
    return true;
  }
  static std::string Path(const std::string& parent, const std::string& k) {
    return parent.empty() ? k : parent + "." + k;
  }
  static std::string Kind(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Map:
        return "a map";
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Null:
        return "nothing";
      case YAML::NodeType::Scalar:
        return "'" + n.Scalar() + "'";
      default:
        return "nothing";
    }
  }
  // A value that may be one scalar or a list of them (scene.targets, scene.resources): `each` is
  // called with its scalars in the file's order; an item that is not one is an error "expected
  // <item>", a value neither scalar nor list "expected <whole>".
  void ScalarOrList(const YAML::Node& n, const std::string& key, const std::string& item,
                    const std::string& whole, const std::function<void(const YAML::Node&)>& each) {
    if (n.IsScalar()) {
      each(n);
    } else if (n.IsSequence()) {
      for (const auto& x : n)
        if (x.IsScalar())
          each(x);
        else
          Error(x, key, "expected " + item + ", got " + Kind(x));
    } else {
      Error(n, key, "expected " + whole + ", got " + Kind(n));
    }
  }
  // Scalars of a map by key; a missing key leaves *out as it is (unless required).
  bool Text(const YAML::Node& map, const std::string& parent, const char* k, std::string* out,
            bool required = false) {
    const YAML::Node n = map[k];
    if (!n) {
      if (required) Error(map, Path(parent, k), "missing (required)");
      return !required;
    }
    if (!n.IsScalar()) {
      Error(n, Path(parent, k), "expected a text, got " + Kind(n));
      return false;
    }
    *out = n.Scalar();
    return true;
  }
  // A path (relative to `dir`) that must name an existing file, or with `folder` a file or folder;
  // *out gets it resolved. A missing key leaves *out as it is (unless required).
  bool FilePath(const YAML::Node& map, const std::string& parent, const char* k, const std::string& dir,
                std::string* out, bool required = false, bool folder = false) {
    std::string text;
    if (!Text(map, parent, k, &text, required) || text.empty()) return text.empty() && !required;
    const std::string path = Resolve(dir, text);
    std::error_code ec;
    if (folder ? !fs::exists(path, ec) : !fs::is_regular_file(path, ec)) {
      Error(map[k], Path(parent, k),
            std::string(folder ? "no such file or folder: " : "no such file: ") + path);
      return false;
    }
    *out = path;
    return true;
  }
  bool Number(const YAML::Node& map, const std::string& parent, const char* k, double* out) {
    const YAML::Node n = map[k];
    if (!n) return true;
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      Error(n, Path(parent, k), "expected a number, got " + Kind(n));
      return false;
    }
    *out = v;
    return true;
  }
  bool Int(const YAML::Node& map, const std::string& parent, const char* k, int* out) {
    const YAML::Node n = map[k];
    if (!n) return true;
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v) || v < -(1LL << 31) || v >= (1LL << 31)) {
      Error(n, Path(parent, k), "expected a whole number, got " + Kind(n));
      return false;
    }
    *out = static_cast<int>(v);
    return true;
  }
  bool Bool(const YAML::Node& map, const std::string& parent, const char* k, bool* out) {
    const YAML::Node n = map[k];
    if (!n) return true;
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      Error(n, Path(parent, k), "expected true or false, got " + Kind(n));
      return false;
    }
    *out = v;
    return true;
  }
  // One of `choices`.
  bool Choice(const YAML::Node& map, const std::string& parent, const char* k,
              const std::vector<std::string>& choices, std::string* out) {
    std::string v = *out;
    if (!Text(map, parent, k, &v)) return false;
    if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
      Error(map[k], Path(parent, k),
            "expected one of " + Join(choices) + ", got '" + v + "'" + DidYouMean(v, choices));
      return false;
    }
    *out = v;
    return true;
  }

 private:
  struct Problem {
    int line, column;  // 1-based; 0: the file as a whole
    std::string text;
  };
  void Add(int line, int column, std::string text) {
    // A default that is wrong is read once per participant: said once.
    for (const Problem& e : errors_)
      if (e.text == text) return;
    errors_.push_back({line, column, std::move(text)});
  }
  std::string file_;
  std::vector<Problem> errors_;
};

// Ids name folders and files of the results (participants/<id>/, subgroups/<name>/), on any file
// system the results may be copied to: what is wrong with `id` as such a name, or "" if nothing.
constexpr std::size_t kMaxIdLength = 64;
std::string IdProblem(const std::string& id) {
  if (id.empty()) return "is empty";
  if (id.size() > kMaxIdLength)
    return "has " + std::to_string(id.size()) + " characters; at most " + std::to_string(kMaxIdLength) +
           " (it names folders)";
  if (!std::all_of(id.begin(), id.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
      }))
    return "use letters, digits, '-', '_' and '.' only (it names folders)";
  if (id.front() == '.')
    return "may not start with '.' (it names folders: '.' and '..' are not names, '.x' is hidden)";
  std::string upper = id.substr(0, id.find('.'));
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  static const std::set<std::string> kReserved = {
      "CON",  "PRN",  "AUX",  "NUL",  "COM1", "COM2", "COM3", "COM4", "COM5", "COM6", "COM7",
      "COM8", "COM9", "LPT1", "LPT2", "LPT3", "LPT4", "LPT5", "LPT6", "LPT7", "LPT8", "LPT9"};
  if (kReserved.count(upper))
    return "is a reserved file name on Windows (the results could not be copied there)";
  return "";
}
std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// pipeline.fixations, or a participant's override of it: the keys given replace the pipeline's;
// options add to its options (the later of two with one name wins), unless the override names
// another method or preset: the pipeline's options were for its own detector, and are dropped.
void ReadFixations(const YAML::Node& f, const std::string& key, Checker& c, Pipeline* p) {
  if (!c.Map(f, key, {"method", "preset", "options", "frame", "eyes", "vendor_blinks"})) return;
  c.Text(f, key, "method", &p->fixation_method);
  c.Text(f, key, "preset", &p->fixation_preset);
  if (f["method"] && !f["preset"]) p->fixation_preset.clear();
  if (f["method"] || f["preset"]) p->fixation_options.clear();
  if (const YAML::Node o = f["options"]) {
    if (!o.IsMap()) {
      c.Error(o, key + ".options", "expected a map of option: value, got " + Checker::Kind(o));
    } else {
      for (const auto& kv : o) {
        if (!kv.second.IsScalar()) {
          c.Error(kv.second, key + ".options." + kv.first.Scalar(),
                  "expected a number or true/false, got " + Checker::Kind(kv.second));
          continue;
        }
        p->fixation_options.push_back(kv.first.Scalar() + "=" + kv.second.Scalar());
      }
    }
  }
  std::string frame = p->fixation_frame.empty() ? "auto" : p->fixation_frame;
  if (c.Choice(f, key, "frame", {"auto", "head", "world"}, &frame))
    p->fixation_frame = frame == "auto" ? "" : frame;
  c.Choice(f, key, "eyes", {"mean", "left", "right", "combined"}, &p->fixation_eyes);
  c.Bool(f, key, "vendor_blinks", &p->vendor_blinks);
}

// The detector that the fixation settings make; a problem is named at `at`.
void MakeDetector(const YAML::Node& at, const std::string& key, Checker& c, Pipeline* p) {
  auto detector = fixations::MakeDetectorConfig(p->fixation_method, p->fixation_preset, p->fixation_options);
  if (!detector.ok()) {
    std::string m = detector.status().message();
    if (m.rfind("--set ", 0) == 0) m = "options." + m.substr(6);  // the command line's wording
    return c.Error(at, key, m);
  }
  p->detector = *detector;
  fixations::AngleOptions& a = p->detector.angles;
  if (p->fixation_frame == "head") a.frame = GazeFrame::kHead;
  if (p->fixation_frame == "world") a.frame = GazeFrame::kWorld;
  a.vendor_blinks = p->vendor_blinks;
  a.eyes = p->fixation_eyes == "left"       ? fixations::EyeChoice::kLeft
           : p->fixation_eyes == "right"    ? fixations::EyeChoice::kRight
           : p->fixation_eyes == "combined" ? fixations::EyeChoice::kCombined
                                            : fixations::EyeChoice::kMean;
}

// pipeline.gaze, or a participant's override: the keys given replace the pipeline's.
void ReadGaze(const YAML::Node& g, const std::string& key, Checker& c, gaze::PorOptions* o) {
  if (!c.Map(g, key, {"method", "eye", "cone_deg", "max_depth_m", "precision_deg"})) return;
  std::string method = gaze::ToString(o->method);
  std::string eye = gaze::ToString(o->eye);
  if (c.Choice(g, key, "method", {"raycast", "vergence", "hybrid"}, &method))
    gaze::ParsePorMethod(method, &o->method);
  if (c.Choice(g, key, "eye", {"cyclopean", "left", "right"}, &eye)) gaze::ParseRayEye(eye, &o->eye);
  double cone = o->use_cone ? o->cone.tolerance_deg : 0;
  c.Number(g, key, "cone_deg", &cone);
  o->use_cone = cone > 0, o->cone.tolerance_deg = cone > 0 ? cone : o->cone.tolerance_deg;
  c.Number(g, key, "max_depth_m", &o->vergence.max_depth_m);
  c.Number(g, key, "precision_deg", &o->vergence.precision_deg);
  if (std::string e = o->Check(); !e.empty()) c.Error(g, key, e);
}

// pipeline.calibration (how calibration_targets are fitted), or a participant's override.
void ReadCalibrationOptions(const YAML::Node& k, const std::string& key, Checker& c,
                            gaze::CalibrationOptions* o) {
  if (!c.Map(
          k, key,
          {"targets_frame", "fit_positions", "position_prior_mm", "fit_depth", "robust_loss_deg", "skip_ms"}))
    return;
  std::string frame = o->targets_frame == gaze::TargetsFrame::kHead    ? "head"
                      : o->targets_frame == gaze::TargetsFrame::kWorld ? "world"
                                                                       : "auto";
  if (c.Choice(k, key, "targets_frame", {"auto", "head", "world"}, &frame))
    o->targets_frame = frame == "head"    ? gaze::TargetsFrame::kHead
                       : frame == "world" ? gaze::TargetsFrame::kWorld
                                          : gaze::TargetsFrame::kAuto;
  c.Bool(k, key, "fit_positions", &o->fit_positions);
  double prior_mm = o->position_prior_m * 1000.0;
  if (c.Number(k, key, "position_prior_mm", &prior_mm)) o->position_prior_m = prior_mm / 1000.0;
  c.Bool(k, key, "fit_depth", &o->fit_depth);
  c.Number(k, key, "robust_loss_deg", &o->robust_loss_deg);
  c.Number(k, key, "skip_ms", &o->skip_ms);
  if (std::string e = o->Check(); !e.empty()) c.Error(k, key, e);
}

void ReadPipeline(const YAML::Node& root, Checker& c, Pipeline* p) {
  p->gaze.method = gaze::PorMethod::kRaycast;
  p->bake.resolution = 0;  // a study models each target no finer than its nearest look resolves
  const YAML::Node n = root["pipeline"];
  if (n &&
      !c.Map(n, "pipeline", {"fixations", "gaze", "calibration", "attention", "textures", "baker", "colors"}))
    return MakeDetector(root, "pipeline.fixations", c, p);
  if (n && n["fixations"]) ReadFixations(n["fixations"], "pipeline.fixations", c, p);
  MakeDetector(n && n["fixations"] ? n["fixations"] : root, "pipeline.fixations", c, p);
  if (!n) return;
  if (const YAML::Node g = n["gaze"]) ReadGaze(g, "pipeline.gaze", c, &p->gaze);
  if (const YAML::Node k = n["calibration"])
    ReadCalibrationOptions(k, "pipeline.calibration", c, &p->calibration);
  heatmap::BakeOptions& b = p->bake;
  if (const YAML::Node a = n["attention"];
      a && c.Map(a, "pipeline.attention", {"kernel", "theta_deg", "cutoff_sigmas", "along_depth"})) {
    std::string kernel = "gaussian";
    if (c.Choice(a, "pipeline.attention", "kernel", {"gaussian", "cone"}, &kernel))
      heatmap::ParseKernel(kernel, &b.model.kernel);
    c.Number(a, "pipeline.attention", "theta_deg", &b.model.theta_deg);
    c.Number(a, "pipeline.attention", "cutoff_sigmas", &b.model.cutoff_sigmas);
    c.Bool(a, "pipeline.attention", "along_depth", &b.model.along_depth);
    if (std::string e = b.model.Check(); !e.empty()) c.Error(a, "pipeline.attention", e);
  }
  if (const YAML::Node t = n["textures"];
      t && c.Map(t, "pipeline.textures", {"resolution", "near_m", "max_resolution", "uv_set"})) {
    c.Int(t, "pipeline.textures", "resolution", &b.resolution);
    c.Number(t, "pipeline.textures", "near_m", &b.near_m);
    c.Int(t, "pipeline.textures", "max_resolution", &b.max_resolution);
    c.Int(t, "pipeline.textures", "uv_set", &b.uv_set);
  }
  if (const YAML::Node k = n["baker"];
      k && c.Map(k, "pipeline.baker", {"backend", "visibility", "shadow_map_resolution", "max_memory_gb"})) {
    std::string backend = heatmap::ToString(p->backend);
    if (c.Choice(k, "pipeline.baker", "backend", {"cpu", "gl", "auto"}, &backend))
      heatmap::ParseBackend(backend, &p->backend);
    std::string vis = heatmap::ToString(b.visibility);
    if (c.Choice(k, "pipeline.baker", "visibility", {"exact", "shadowmap", "none"}, &vis))
      heatmap::ParseVisibility(vis, &b.visibility);
    c.Int(k, "pipeline.baker", "shadow_map_resolution", &b.shadow_map_resolution);
    double gb = 0;
    if (c.Number(k, "pipeline.baker", "max_memory_gb", &gb)) {
      if (gb < 0)
        c.Error(k["max_memory_gb"], "pipeline.baker.max_memory_gb", "must be ≥ 0 (0: what the machine has)");
      b.max_memory_bytes = static_cast<std::uint64_t>(std::max(0.0, gb) * 1e9);
    }
    if (p->backend == heatmap::Backend::kGl && b.visibility == heatmap::Visibility::kExact)
      c.Error(k, "pipeline.baker",
              "the gl backend has depth maps, not exact rays: give visibility: shadowmap (or none)");
  }
  if (std::string e = b.Check(); !e.empty() && e.rfind("model.", 0) != 0) c.Error(n, "pipeline", e);
  heatmap::ColorOptions& col = p->color;
  if (const YAML::Node k = n["colors"];
      k && c.Map(k, "pipeline.colors", {"colormap", "scale", "percentile", "absolute_s"})) {
    c.Text(k, "pipeline.colors", "colormap", &col.colormap);
    std::string scale = "max";
    if (c.Choice(k, "pipeline.colors", "scale", {"max", "percentile", "absolute"}, &scale))
      heatmap::ParseScale(scale, &col.scale);
    c.Number(k, "pipeline.colors", "percentile", &col.percentile);
    c.Number(k, "pipeline.colors", "absolute_s", &col.absolute_s);
    if (std::string e = col.Check(); !e.empty()) c.Error(k, "pipeline.colors", e);
  }
}

// A participant's own pipeline: the study's, with the fixations, gaze and calibration it gives.
void ReadParticipantPipeline(const YAML::Node& pp, const std::string& key, Checker& c, Pipeline* p) {
  if (!pp.IsMap())
    return c.Error(pp, key, "expected a map of fixations, gaze, calibration, got " + Checker::Kind(pp));
  const std::vector<std::string> own = {"fixations", "gaze", "calibration"};
  for (const auto& kv : pp) {
    const std::string k = kv.first.Scalar();
    if (k == "attention" || k == "textures" || k == "baker" || k == "colors")
      c.Error(kv.first, Checker::Path(key, k),
              "is the study's, the same for every participant (their textures are summed and compared on one "
              "scale): set it in pipeline." +
                  k);
    else if (std::find(own.begin(), own.end(), k) == own.end())
      c.Error(kv.first, Checker::Path(key, k),
              "unknown key (expected one of: " + Join(own) + ")" + DidYouMean(k, own));
  }
  if (const YAML::Node f = pp["fixations"]) {
    ReadFixations(f, key + ".fixations", c, p);
    MakeDetector(f, key + ".fixations", c, p);
  }
  if (const YAML::Node g = pp["gaze"]) ReadGaze(g, key + ".gaze", c, &p->gaze);
  if (const YAML::Node k = pp["calibration"])
    ReadCalibrationOptions(k, key + ".calibration", c, &p->calibration);
}

// The keys a participant may give, and `defaults` for all of them (besides id and recording).
const std::vector<std::string> kSettingKeys = {"attributes",
                                               "format",
                                               "mapping",
                                               "screen",
                                               "min_confidence",
                                               "on_malformed",
                                               "non_monotonic",
                                               "duplicates",
                                               "clock_jumps",
                                               "head_poses",
                                               "head_fixed",
                                               "head_pose_offset_ms",
                                               "head_pose_drift_ppm",
                                               "pupil_marker_size_m",
                                               "object_poses",
                                               "calibration",
                                               "calibration_targets",
                                               "analysis_start_s",
                                               "analysis_end_s",
                                               "animation_start_s",
                                               "trials"};

// A reader policy by name (the command line's choices).
template <class E>
void Policy(const YAML::Node& map, const std::string& key, const char* k, Checker& c,
            const std::vector<std::pair<std::string, E>>& choices, E* out) {
  std::vector<std::string> names;
  std::string now;
  for (const auto& [name, v] : choices) {
    names.push_back(name);
    if (v == *out) now = name;
  }
  if (!c.Choice(map, key, k, names, &now)) return;
  for (const auto& [name, v] : choices)
    if (name == now) *out = v;
}

// The reading keys of a participant or of defaults, onto `o`.
void ReadReading(const YAML::Node& p, const std::string& key, const std::string& dir,
                 const std::vector<std::string>& formats, Checker& c, ingest::IngestOptions* o) {
  if (c.Text(p, key, "format", &o->format) && !o->format.empty() &&
      std::find(formats.begin(), formats.end(), o->format) == formats.end())
    c.Error(p["format"], key + ".format",
            "unknown format '" + o->format + "' (expected one of: " + Join(formats) + ")" +
                DidYouMean(o->format, formats));
  std::string mapping;
  if (c.FilePath(p, key, "mapping", dir, &mapping) && !mapping.empty()) o->mapping_file = mapping;
  if (const YAML::Node sc = p["screen"]) {
    const std::string k = key + ".screen";
    if (c.Map(sc, k, {"width_m", "height_m", "width_px", "height_px", "distance_m"})) {
      ScreenGeometry g;
      for (const char* f : {"width_m", "height_m", "width_px", "height_px", "distance_m"})
        if (!sc[f])
          c.Error(sc, k + "." + f,
                  "missing (a screen needs width_m, height_m, width_px, height_px, distance_m)");
      c.Number(sc, k, "width_m", &g.width_m);
      c.Number(sc, k, "height_m", &g.height_m);
      c.Int(sc, k, "width_px", &g.width_px);
      c.Int(sc, k, "height_px", &g.height_px);
      c.Number(sc, k, "distance_m", &g.distance_m);
      if (g.valid())
        o->screen = g;
      else
        c.Error(sc, k, "every size and the distance must be > 0");
    }
  }
  if (c.Number(p, key, "min_confidence", &o->min_confidence) &&
      !(o->min_confidence >= 0 && o->min_confidence <= 1))
    c.Error(p["min_confidence"], key + ".min_confidence", "must be in [0, 1]");
  using ingest::AnomalyPolicy;
  using ingest::MalformedRowPolicy;
  Policy<MalformedRowPolicy>(p, key, "on_malformed", c,
                             {{"error", MalformedRowPolicy::kError}, {"skip", MalformedRowPolicy::kSkip}},
                             &o->on_malformed);
  const std::vector<std::pair<std::string, AnomalyPolicy>> policies = {
      {"warn", AnomalyPolicy::kWarn}, {"error", AnomalyPolicy::kError}, {"repair", AnomalyPolicy::kRepair}};
  Policy(p, key, "non_monotonic", c, policies, &o->timestamps.non_monotonic);
  Policy(p, key, "duplicates", c, policies, &o->timestamps.duplicates);
  Policy<AnomalyPolicy>(p, key, "clock_jumps", c,
                        {{"warn", AnomalyPolicy::kWarn}, {"error", AnomalyPolicy::kError}},
                        &o->timestamps.clock_jumps);
}

// participants[].trials (or defaults'): one of markers, table, labels, window_s.
void ReadTrials(const YAML::Node& t, const std::string& key, const std::string& dir, Checker& c,
                TrialSource* out) {
  if (!c.Map(t, key, {"markers", "table", "clock", "labels", "window_s"})) return;
  int given = 0;
  for (const char* k : {"markers", "table", "labels", "window_s"}) given += t[k] ? 1 : 0;
  if (given != 1)
    return c.Error(t, key,
                   "give one of markers, table, labels or window_s (got " + std::to_string(given) + ")");
  *out = TrialSource{};
  if (const YAML::Node m = t["markers"]) {
    const std::string mk = key + ".markers";
    if (!c.Map(m, mk, {"start", "end", "condition", "kind"})) return;
    out->kind = TrialSource::Kind::kMarkers;
    c.Text(m, mk, "start", &out->markers.start, true);
    c.Text(m, mk, "end", &out->markers.end);
    c.Text(m, mk, "condition", &out->markers.condition);
    c.Text(m, mk, "kind", &out->markers.kind);
    // A pattern that does not compile is named here, not once per participant's run.
    for (const char* k : {"start", "end", "condition"}) {
      const YAML::Node x = m[k];
      if (!x || !x.IsScalar()) continue;
      if (auto r = SegmentsFromMarkers({}, {x.Scalar(), "", "", ""}, 0); !r.ok() && !x.Scalar().empty())
        c.Error(x, mk + "." + k,
                "'" + x.Scalar() + "' is not a regular expression (ECMAScript, as JavaScript's)");
    }
  } else if (t["table"]) {
    out->kind = TrialSource::Kind::kTable;
    c.FilePath(t, key, "table", dir, &out->table, true);
    std::string clock = "start";
    if (c.Choice(t, key, "clock", {"start", "recording"}, &clock))
      out->recording_clock = clock == "recording";
  } else if (t["labels"]) {
    out->kind = TrialSource::Kind::kLabels;
    c.Text(t, key, "labels", &out->labels, true);
  } else {
    out->kind = TrialSource::Kind::kWindows;
    if (c.Number(t, key, "window_s", &out->window_s) && !(out->window_s > 0))
      c.Error(t["window_s"], key + ".window_s", "must be > 0 seconds");
  }
  if (t["clock"] && out->kind != TrialSource::Kind::kTable)
    c.Error(t["clock"], key + ".clock", "is for a trials table's times");
}

void ReadAttributes(const YAML::Node& a, const std::string& key, Checker& c, Attributes* out) {
  if (!a.IsMap()) return c.Error(a, key, "expected a map of name: value, got " + Checker::Kind(a));
  for (const auto& kv : a) {
    if (!kv.second.IsScalar()) {
      c.Error(kv.second, key + "." + kv.first.Scalar(),
              "expected a text or a number, got " + Checker::Kind(kv.second));
      continue;
    }
    Attribute at{kv.second.Scalar(), std::nullopt};
    double v = 0;
    if (YAML::convert<double>::decode(kv.second, v) && std::isfinite(v)) at.number = v;
    (*out)[kv.first.Scalar()] = at;
  }
}

// head_poses: {from: markers, ...} onto `out` (what a participant does not give stays as defaults
// gave it).
void ReadMarkerHeadPoses(const YAML::Node& h, const std::string& key, const std::string& dir, Checker& c,
                         std::optional<MarkerHeadPoses>* out) {
  static const std::vector<std::string> kKeys = {"from",
                                                 "video",
                                                 "intrinsics",
                                                 "markers",
                                                 "family",
                                                 "max_rms_px",
                                                 "smooth",
                                                 "acceleration_m_s2",
                                                 "angular_acceleration_deg_s2"};
  if (!c.Map(h, key, kKeys)) return;
  std::string from;
  if (!c.Text(h, key, "from", &from, true)) return;
  if (from != "markers") return c.Error(h["from"], key + ".from", "expected markers, got '" + from + "'");
  MarkerHeadPoses m = out->value_or(MarkerHeadPoses{});
  c.FilePath(h, key, "video", dir, &m.video, false, true);
  c.FilePath(h, key, "intrinsics", dir, &m.intrinsics);
  c.FilePath(h, key, "markers", dir, &m.markers);
  if (c.Text(h, key, "family", &m.options.family) && !tracking::IsMarkerFamily(m.options.family))
    c.Error(
        h["family"], key + ".family",
        "unknown family '" + m.options.family + "' (expected one of " + tracking::MarkerFamilyNames() + ")");
  c.Number(h, key, "max_rms_px", &m.options.pose.max_rms_px);
  c.Bool(h, key, "smooth", &m.options.smooth.enabled);
  c.Number(h, key, "acceleration_m_s2", &m.options.smooth.acceleration_m_s2);
  c.Number(h, key, "angular_acceleration_deg_s2", &m.options.smooth.angular_acceleration_deg_s2);
  if (std::string e = tracking::IsMarkerFamily(m.options.family) ? m.options.Check() : ""; !e.empty())
    c.Error(h, key, e);
  *out = m;
}

// The setting keys (kSettingKeys) of a participant or of defaults, onto `part`: what the node does
// not give stays as it is (the defaults').
void ReadSettings(const YAML::Node& p, const std::string& key, const std::string& dir,
                  const std::vector<std::string>& formats, Checker& c, Participant* part) {
  if (const YAML::Node a = p["attributes"]) ReadAttributes(a, key + ".attributes", c, &part->attributes);
  ReadReading(p, key, dir, formats, c, &part->reading);
  if (const YAML::Node h = p["head_poses"]; h && h.IsMap()) {
    ReadMarkerHeadPoses(h, key + ".head_poses", dir, c, &part->head_from_markers);
    part->head_poses.clear();
  } else if (h) {
    c.FilePath(p, key, "head_poses", dir, &part->head_poses);
    part->head_from_markers.reset();
  }
  c.Bool(p, key, "head_fixed", &part->head_fixed);
  c.Number(p, key, "head_pose_offset_ms", &part->head_pose_options.offset_ms);
  c.Number(p, key, "head_pose_drift_ppm", &part->head_pose_options.drift_ppm);
  c.Number(p, key, "pupil_marker_size_m", &part->head_pose_options.pupil_marker_size_m);
  if (std::string e = part->head_pose_options.Check(); !e.empty()) c.Error(p, key, e);
  c.FilePath(p, key, "object_poses", dir, &part->object_poses);
  c.FilePath(p, key, "calibration", dir, &part->calibration);
  c.FilePath(p, key, "calibration_targets", dir, &part->calibration_targets);
  c.Number(p, key, "analysis_start_s", &part->analysis_start_s);
  c.Number(p, key, "analysis_end_s", &part->analysis_end_s);
  c.Number(p, key, "animation_start_s", &part->animation_start_s);
  if (const YAML::Node t = p["trials"]) ReadTrials(t, key + ".trials", dir, c, &part->trials);
}

// What only the whole of a participant's settings (its own over the defaults) can break; each
// problem is named where the participant gives the key, else where defaults do.
void CheckSettings(const YAML::Node& p, const YAML::Node& defaults, const std::string& key, Checker& c,
                   const Participant& part) {
  auto at = [&](const char* k) -> std::pair<YAML::Node, std::string> {
    if (p[k]) return {p[k], key + "." + k};
    return {defaults && defaults[k] ? defaults[k] : p, std::string("defaults.") + k};
  };
  auto error = [&](const char* k, const std::string& what) {
    const auto [node, path] = at(k);
    c.Error(node, path, what);
  };
  if (!part.calibration.empty() && !part.calibration_targets.empty())
    error("calibration_targets",
          "give calibration (a fitted file) or calibration_targets (fit it here), not both");
  if (part.analysis_start_s < 0)
    error("analysis_start_s", "must be ≥ 0 (seconds from the recording's start)");
  if (part.analysis_end_s != 0 && !(part.analysis_end_s > part.analysis_start_s))
    error("analysis_end_s", "must be after analysis_start_s");
  if (part.head_fixed && (!part.head_poses.empty() || part.head_from_markers))
    error("head_fixed", "give head_poses or head_fixed, not both");
}

// A participant's rows of its trials table (read once per table); none is an error.
void TableRows(const YAML::Node& at, const std::string& key, Checker& c,
               std::map<std::string, Result<std::vector<TrialRow>>>* tables, Participant* part) {
  const std::string& path = part->trials.table;
  auto it = tables->find(path);
  if (it == tables->end()) it = tables->emplace(path, ReadTrialsTable(path)).first;
  if (!it->second.ok()) return c.Error(at, key + ".table", it->second.status().message());
  for (const TrialRow& r : *it->second)
    if (r.participant == part->id) part->trials.rows.push_back(r);
  if (part->trials.rows.empty())
    c.Error(at, key + ".table", path + " has no row for participant '" + part->id + "'");
}

void ReadParticipants(const YAML::Node& root, const std::string& dir, Checker& c, Study* s) {
  const YAML::Node ps = root["participants"];
  if (!ps) return c.Error(root, "participants", "missing (required): a list of participants");
  if (!ps.IsSequence() || ps.size() == 0)
    return c.Error(ps, "participants", "expected a list of participants, got " + Checker::Kind(ps));
  std::vector<std::string> formats;
  for (const ingest::FormatInfo& f : ingest::ListFormats()) formats.push_back(f.name);
  // What every participant has unless it gives its own.
  Participant base;
  const YAML::Node defaults = root["defaults"];
  if (defaults && c.Map(defaults, "defaults", kSettingKeys))
    ReadSettings(defaults, "defaults", dir, formats, c, &base);
  std::vector<std::string> keys = {"id", "recording", "pipeline"};
  keys.insert(keys.end(), kSettingKeys.begin(), kSettingKeys.end());
  std::map<std::string, int> first_line;
  std::map<std::string, Result<std::vector<TrialRow>>> tables;  // each read once
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const YAML::Node p = ps[i];
    const std::string key = "participants[" + std::to_string(i) + "]";
    if (!c.Map(p, key, keys)) continue;
    Participant part = base;
    part.line = static_cast<int>(p.Mark().line) + 1;
    if (c.Text(p, key, "id", &part.id, true)) {
      if (const std::string why = IdProblem(part.id); !why.empty()) {
        c.Error(p["id"], key + ".id", "'" + Excerpt(part.id, 40) + "' " + why);
      } else if (auto [it, fresh] = first_line.emplace(Lower(part.id), part.line); !fresh) {
        // Case-insensitive file systems (macOS, Windows) would merge their folders.
        c.Error(p["id"], key + ".id",
                "'" + part.id + "' is used twice (first at line " + std::to_string(it->second) +
                    ", letter case aside)");
      }
    }
    c.FilePath(p, key, "recording", dir, &part.recording, true, /*folder=*/true);
    ReadSettings(p, key, dir, formats, c, &part);
    part.attributes["id"] = Attribute{part.id, std::nullopt};
    CheckSettings(p, defaults, key, c, part);
    if (part.trials.kind == TrialSource::Kind::kTable && !part.trials.table.empty())
      TableRows(p["trials"] ? p["trials"] : defaults["trials"],
                p["trials"] ? key + ".trials" : "defaults.trials", c, &tables, &part);
    if (const YAML::Node pp = p["pipeline"]) {
      part.pipeline = s->pipeline;
      ReadParticipantPipeline(pp, key + ".pipeline", c, &*part.pipeline);
    }
    s->participants.push_back(std::move(part));
  }
}

// A within-subject comparison: {conditions: [a, b], subgroup: name (default all)}.
void ReadWithin(const YAML::Node& n, const std::string& key, const std::vector<std::string>& names,
                const std::set<std::string>& failed, Checker& c, Study* s) {
  if (!c.Map(n, key, {"conditions", "subgroup"})) return;
  const YAML::Node conds = n["conditions"];
  if (!conds || !conds.IsSequence() || conds.size() != 2 || !conds[0].IsScalar() || !conds[1].IsScalar() ||
      conds[0].Scalar().empty() || conds[1].Scalar().empty())
    return c.Error(
        conds ? conds : n, key + ".conditions",
        "expected a pair of condition names, [a, b], got " + (conds ? Checker::Kind(conds) : "nothing"));
  Comparison comp;
  comp.condition_a = conds[0].Scalar(), comp.condition_b = conds[1].Scalar();
  if (comp.condition_a == comp.condition_b)
    return c.Error(conds, key + ".conditions", "compares condition '" + comp.condition_a + "' with itself");
  std::string group = "all";
  c.Text(n, key, "subgroup", &group);
  const auto it = std::find(names.begin(), names.end(), group);
  if (it == names.end()) {
    if (!failed.count(group))
      c.Error(
          n["subgroup"] ? n["subgroup"] : n, key + ".subgroup",
          "no subgroup named '" + group + "' (subgroups: " + Join(names) + ")" + DidYouMean(group, names));
    return;
  }
  comp.a = comp.b = static_cast<std::size_t>(it - names.begin());
  bool trials = false;
  for (std::size_t m : s->subgroups[comp.a].members)
    trials |= s->participants[m].trials.kind != TrialSource::Kind::kNone;
  if (!trials)
    return c.Error(n, key,
                   "compares conditions, but no participant of '" + group +
                       "' has trials (participants[].trials gives them, with their conditions)");
  s->comparisons.push_back(comp);
}

void ReadSubgroups(const YAML::Node& root, Checker& c, Study* s) {
  std::set<std::string> known;
  for (const Participant& p : s->participants)
    for (const auto& [k, v] : p.attributes) known.insert(k);
  std::set<std::string> failed;  // subgroups with an error: comparisons naming them add none
  auto add = [&](const std::string& name, const std::string& expr, const YAML::Node& at) {
    failed.insert(name);
    auto f = Filter::Parse(expr);
    if (!f.ok()) return c.Error(at, "subgroups." + name, "'" + expr + "': " + f.status().message());
    for (const std::string& a : f->names())
      if (!known.count(a)) {
        const std::vector<std::string> names(known.begin(), known.end());
        return c.Error(at, "subgroups." + name,
                       "no participant has the attribute '" + a + "' (they have: " + Join(names) + ")" +
                           DidYouMean(a, names));
      }
    failed.erase(name);
    Subgroup g{name, std::move(*f), {}};
    for (std::size_t i = 0; i < s->participants.size(); ++i)
      if (g.filter.Matches(s->participants[i].attributes)) g.members.push_back(i);
    s->subgroups.push_back(std::move(g));
  };
  const YAML::Node n = root["subgroups"];
  if (n && !n.IsMap()) c.Error(n, "subgroups", "expected a map of name: filter, got " + Checker::Kind(n));
  const bool has_all = n && n.IsMap() && n["all"];
  if (!has_all) add("all", "true", root);
  if (n && n.IsMap())
    for (const auto& kv : n) {
      const std::string name = kv.first.Scalar();
      if (const std::string why = IdProblem(name); !why.empty()) {
        failed.insert(name);
        c.Error(kv.first, "subgroups." + Excerpt(name, 40), "the name " + why);
        continue;
      }
      if (!kv.second.IsScalar()) {
        failed.insert(name);
        c.Error(kv.second, "subgroups." + name,
                "expected a filter such as group == \"expert\", got " + Checker::Kind(kv.second));
        continue;
      }
      add(name, kv.second.Scalar(), kv.second);
    }
  const YAML::Node cmp = root["comparisons"];
  if (!cmp) return;
  if (!cmp.IsSequence())
    return c.Error(cmp, "comparisons",
                   "expected a list of [subgroup, subgroup] pairs, got " + Checker::Kind(cmp));
  std::vector<std::string> names;
  for (const Subgroup& g : s->subgroups) names.push_back(g.name);
  for (std::size_t i = 0; i < cmp.size(); ++i) {
    const YAML::Node pair = cmp[i];
    const std::string key = "comparisons[" + std::to_string(i) + "]";
    if (pair.IsMap()) {
      ReadWithin(pair, key, names, failed, c, s);
      continue;
    }
    if (!pair.IsSequence() || pair.size() != 2 || !pair[0].IsScalar() || !pair[1].IsScalar()) {
      c.Error(pair, key,
              "expected a pair of subgroup names, [a, b], or {conditions: [a, b], subgroup: name}, got " +
                  Checker::Kind(pair));
      continue;
    }
    Comparison comp;
    bool ok = true;
    for (int side = 0; side < 2; ++side) {
      const std::string g = pair[side].Scalar();
      const auto it = std::find(names.begin(), names.end(), g);
      if (it == names.end()) {
        if (!failed.count(g))
          c.Error(pair[side], key,
                  "no subgroup named '" + g + "' (subgroups: " + Join(names) + ")" + DidYouMean(g, names));
        ok = false;
        continue;
      }
      (side == 0 ? comp.a : comp.b) = static_cast<std::size_t>(it - names.begin());
    }
    if (!ok) continue;
    if (comp.a == comp.b) {
      c.Error(pair, key, "compares '" + names[comp.a] + "' with itself");
      continue;
    }
    for (std::size_t g : {comp.a, comp.b})
      if (s->subgroups[g].members.empty())
        c.Error(
            pair, key,
            "subgroup '" + names[g] + "' (" + s->subgroups[g].filter.expression() + ") holds no participant");
    s->comparisons.push_back(comp);
  }
}

// scene.resources: a folder or a list of folders, each relative to the study file's.
void ReadResourceFolders(const YAML::Node& r, const std::string& dir, Checker& c,
                         std::vector<std::string>* out) {
  const std::string folders = "a folder, or a list of folders";
  c.ScalarOrList(r, "scene.resources", folders, folders, [&](const YAML::Node& x) {
    if (x.Scalar().empty())
      return c.Error(x, "scene.resources", "expected " + folders + ", got " + Checker::Kind(x));
    const std::string path = Resolve(dir, x.Scalar());
    std::error_code ec;
    if (!fs::is_directory(path, ec)) return c.Error(x, "scene.resources", "no such folder: " + path);
    out->push_back(path);
  });
}

}  // namespace

Result<Study> ParseStudy(const std::string& text, const std::string& path) {
  Checker c(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ParseError(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": not valid YAML: " + e.msg);
  }
  Study s;
  s.path = path;
  s.dir = fs::absolute(fs::path(path)).parent_path().lexically_normal().string();
  if (!root.IsMap())
    return ParseError(path +
                      ": expected a study (a map with scene, participants, pipeline, subgroups, ...), got " +
                      Checker::Kind(root));
  c.Map(root, "",
        {"study", "scene", "defaults", "participants", "pipeline", "subgroups", "comparisons", "statistics",
         "outputs"});
  s.name = fs::path(path).stem().string();
  c.Text(root, "", "study", &s.name);
  if (const std::string why = IdProblem(s.name); !why.empty())
    c.Error(root["study"], "study", "'" + Excerpt(s.name, 40) + "' " + why);
  if (const YAML::Node sc = root["scene"]; !sc) {
    c.Error(root, "scene", "missing (required): the scene file and its targets");
  } else if (c.Map(sc, "scene",
                   {"file", "targets", "resources", "registration", "loop_animations", "share_instances"})) {
    c.FilePath(sc, "scene", "file", s.dir, &s.scene, true);
    if (const YAML::Node t = sc["targets"])
      c.ScalarOrList(t, "scene.targets", "a node name pattern", "a pattern or a list of patterns",
                     [&](const YAML::Node& x) { s.targets.push_back(x.Scalar()); });
    if (const YAML::Node r = sc["resources"]) ReadResourceFolders(r, s.dir, c, &s.scene_resources);
    c.FilePath(sc, "scene", "registration", s.dir, &s.registration);
    c.Bool(sc, "scene", "loop_animations", &s.loop_animations);
    c.Bool(sc, "scene", "share_instances", &s.share_instances);
  }
  ReadPipeline(root, c, &s.pipeline);
  ReadParticipants(root, s.dir, c, &s);
  ReadSubgroups(root, c, &s);
  if (const YAML::Node st = root["statistics"]; st && c.Map(st, "statistics", {"permutations", "seed"})) {
    c.Int(st, "statistics", "permutations", &s.permutations);
    if (s.permutations < 0 || s.permutations > 1'000'000)
      c.Error(st["permutations"], "statistics.permutations", "must be in [0, 1000000]");
    int seed = static_cast<int>(s.seed);
    c.Int(st, "statistics", "seed", &seed);
    s.seed = static_cast<std::uint32_t>(seed);
  }
  s.out = (fs::path(s.dir) / (s.name + "-results")).string();
  if (const YAML::Node o = root["outputs"];
      o && c.Map(o, "outputs",
                 {"dir", "renders", "render_width", "render_height", "render_targets", "render_colors",
                  "trial_textures"})) {
    std::string dir;
    if (c.Text(o, "outputs", "dir", &dir) && !dir.empty()) s.out = Resolve(s.dir, dir);
    c.Bool(o, "outputs", "renders", &s.renders);
    c.Bool(o, "outputs", "trial_textures", &s.trial_textures);
    for (auto [k, v] :
         {std::pair<const char*, int*>{"render_width", &s.render_width}, {"render_height", &s.render_height}})
      if (c.Int(o, "outputs", k, v) && (*v < 16 || *v > 8192))
        c.Error(o[k], std::string("outputs.") + k, "must be 16 to 8192 pixels");
    std::string colors = heatmap::SceneColorsName(s.render_scene_colors);
    if (c.Choice(o, "outputs", "render_colors", {"grey", "original"}, &colors))
      heatmap::ParseSceneColors(colors, &s.render_scene_colors);
    if (c.Int(o, "outputs", "render_targets", &s.render_targets) &&
        (s.render_targets < 0 || s.render_targets > 100))
      c.Error(o["render_targets"], "outputs.render_targets", "must be in [0, 100]");
  }
  if (!c.ok()) {
    std::string all;
    for (const std::string& e : c.errors()) all += (all.empty() ? "" : "\n") + e;
    return InvalidArgument(all);
  }
  return s;
}

namespace {

std::string ReadingSettings(const ingest::IngestOptions& o) {
  std::string s = "format=" + o.format + " on_malformed=" + std::to_string(static_cast<int>(o.on_malformed)) +
                  " non_monotonic=" + std::to_string(static_cast<int>(o.timestamps.non_monotonic)) +
                  " duplicates=" + std::to_string(static_cast<int>(o.timestamps.duplicates)) +
                  " clock_jumps=" + std::to_string(static_cast<int>(o.timestamps.clock_jumps)) +
                  " min_confidence=" + ExactText(o.min_confidence);
  if (o.screen) {
    const ScreenGeometry& g = *o.screen;
    s += " screen=" + ExactText(g.width_m) + "," + ExactText(g.height_m) + "," + std::to_string(g.width_px) +
         "," + std::to_string(g.height_px) + "," + ExactText(g.distance_m);
  }
  return s;
}

std::string FixationSettings(const Pipeline& p) {
  std::string s = "method=" + p.fixation_method + " preset=" + p.fixation_preset;
  for (const std::string& o : p.fixation_options) s += " " + o;
  s += " frame=" + p.fixation_frame + " eyes=" + p.fixation_eyes +
       " vendor_blinks=" + std::to_string(p.vendor_blinks);
  return s;
}

std::string CalibrationSettings(const gaze::CalibrationOptions& o) {
  return "targets_frame=" + std::to_string(static_cast<int>(o.targets_frame)) +
         " fit_positions=" + std::to_string(o.fit_positions) +
         " position_prior_m=" + ExactText(o.position_prior_m) + " fit_depth=" + std::to_string(o.fit_depth) +
         " robust_loss_deg=" + ExactText(o.robust_loss_deg) + " skip_ms=" + ExactText(o.skip_ms);
}

std::string GazeSettings(const gaze::PorOptions& g) {
  return std::string("method=") + gaze::ToString(g.method) +
         " eye=" + std::to_string(static_cast<int>(g.eye)) +
         " cone=" + (g.use_cone ? ExactText(g.cone.tolerance_deg) : "off") +
         " max_depth_m=" + ExactText(g.vergence.max_depth_m) +
         " precision_deg=" + ExactText(g.vergence.precision_deg);
}

std::string BakeSettings(const Pipeline& p) { return heatmap::SettingsText(p.bake, p.backend); }

}  // namespace

const Pipeline& PipelineOf(const Study& study, const Participant& p) {
  return p.pipeline ? *p.pipeline : study.pipeline;
}

StageSettings SettingsOf(const Study& study, std::size_t i) {
  const Participant& p = study.participants.at(i);
  const Pipeline& pipeline = PipelineOf(study, p);
  StageSettings s;
  const scene::PoseFileOptions& hp = p.head_pose_options;
  s.events = ReadingSettings(p.reading) + " head_fixed=" + std::to_string(p.head_fixed) +
             " head_pose_offset_ms=" + ExactText(hp.offset_ms) +
             " head_pose_drift_ppm=" + ExactText(hp.drift_ppm) +
             " pupil_marker_size_m=" + ExactText(hp.pupil_marker_size_m) + " " + FixationSettings(pipeline);
  s.events += " " + CalibrationSettings(pipeline.calibration);
  const TrialSource& tr = p.trials;
  s.events += " trials=" + std::to_string(static_cast<int>(tr.kind));
  if (tr.kind == TrialSource::Kind::kMarkers)
    s.events += " start=" + tr.markers.start + " end=" + tr.markers.end +
                " condition=" + tr.markers.condition + " kind=" + tr.markers.kind;
  if (tr.kind == TrialSource::Kind::kTable) s.events += " clock=" + std::to_string(tr.recording_clock);
  if (tr.kind == TrialSource::Kind::kLabels) s.events += " labels=" + tr.labels;
  if (tr.kind == TrialSource::Kind::kWindows) s.events += " window_s=" + ExactText(tr.window_s);
  auto file = [](std::vector<std::string>* to, const char* role, const std::string& path) {
    if (!path.empty()) to->push_back(std::string(role) + "=" + path);
  };
  if (const std::optional<MarkerHeadPoses>& m = p.head_from_markers) {
    const tracking::TrackOptions& o = m->options;
    s.markers = "family=" + o.family + " max_rms_px=" + ExactText(o.pose.max_rms_px) +
                " smooth=" + std::to_string(o.smooth.enabled) +
                " acceleration_m_s2=" + ExactText(o.smooth.acceleration_m_s2) +
                " angular_acceleration_deg_s2=" + ExactText(o.smooth.angular_acceleration_deg_s2);
    file(&s.markers_files, "intrinsics", m->intrinsics);
    file(&s.markers_files, "markers", m->markers);
  }
  file(&s.events_files, "mapping", p.reading.mapping_file.string());
  file(&s.events_files, "head_poses", p.head_poses);
  if (!p.head_poses.empty()) file(&s.events_files, "registration", study.registration);
  file(&s.events_files, "calibration", p.calibration);
  file(&s.events_files, "calibration_targets", p.calibration_targets);
  file(&s.events_files, "trials", p.trials.table);
  file(&s.gaze_files, "object_poses", p.object_poses);
  if (!p.object_poses.empty()) file(&s.gaze_files, "registration", study.registration);
  s.gaze = GazeSettings(pipeline.gaze) + " analysis_s=" + ExactText(p.analysis_start_s) + "-" +
           ExactText(p.analysis_end_s) + " animation_start_s=" + ExactText(p.animation_start_s) +
           " loop=" + std::to_string(study.loop_animations) + " head_fixed=" + std::to_string(p.head_fixed) +
           " share_instances=" + std::to_string(study.share_instances);
  for (const std::string& t : study.targets) s.gaze += " target=" + t;
  s.bake = BakeSettings(study.pipeline) + " share_instances=" + std::to_string(study.share_instances) +
           " trial_textures=" + std::to_string(study.trial_textures);
  const heatmap::ColorOptions& c = study.pipeline.color;
  s.summary = "colormap=" + c.colormap + " scale=" + std::to_string(static_cast<int>(c.scale)) +
              " percentile=" + ExactText(c.percentile) + " absolute_s=" + ExactText(c.absolute_s);
  return s;
}

Result<Study> LoadStudy(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return NotFound(path + ": cannot open the study file");
  std::stringstream buf;
  buf << f.rdbuf();
  return ParseStudy(buf.str(), path);
}

}  // namespace regard::studies
