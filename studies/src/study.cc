#include "regard/studies/study.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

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
    errors_.push_back(where + ": " + key + ": " + what);
  }
  void ErrorAtLine(int line, const std::string& key, const std::string& what) {
    errors_.push_back(file_ + ":" + std::to_string(line) + ": " + key + ": " + what);
  }
  bool ok() const { return errors_.empty(); }
  const std::vector<std::string>& errors() const { return errors_; }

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
  void ScalarOrList(const YAML::Node& n, const std::string& key, const std::string& item, const std::string& whole,
                    const std::function<void(const YAML::Node&)>& each) {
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
  std::string file_;
  std::vector<std::string> errors_;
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
  if (id.front() == '.') return "may not start with '.' (it names folders: '.' and '..' are not names, '.x' is hidden)";
  std::string upper = id.substr(0, id.find('.'));
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  static const std::set<std::string> kReserved = {"CON", "PRN", "AUX", "NUL", "COM1", "COM2", "COM3", "COM4",
                                                  "COM5", "COM6", "COM7", "COM8", "COM9", "LPT1", "LPT2", "LPT3",
                                                  "LPT4", "LPT5", "LPT6", "LPT7", "LPT8", "LPT9"};
  if (kReserved.count(upper)) return "is a reserved file name on Windows (the results could not be copied there)";
  return "";
}
std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void ReadPipeline(const YAML::Node& root, Checker& c, Pipeline* p) {
  p->gaze.method = gaze::PorMethod::kRaycast;
  p->bake.resolution = 0;  // a study models each target no finer than its nearest look resolves
  const YAML::Node n = root["pipeline"];
  if (n && !c.Map(n, "pipeline", {"fixations", "gaze", "attention", "textures", "baker", "colors"})) return;
  if (!n) {
    p->detector = *fixations::MakeDetectorConfig(p->fixation_method, p->fixation_preset, {});
    return;
  }
  if (const YAML::Node f = n["fixations"];
      f && c.Map(f, "pipeline.fixations", {"method", "preset", "options"})) {
    c.Text(f, "pipeline.fixations", "method", &p->fixation_method);
    c.Text(f, "pipeline.fixations", "preset", &p->fixation_preset);
    if (f["method"] && !f["preset"]) p->fixation_preset.clear();
    if (const YAML::Node o = f["options"]) {
      if (!o.IsMap()) {
        c.Error(o, "pipeline.fixations.options", "expected a map of option: value, got " + Checker::Kind(o));
      } else {
        for (const auto& kv : o) {
          if (!kv.second.IsScalar()) {
            c.Error(kv.second, "pipeline.fixations.options." + kv.first.Scalar(),
                    "expected a number or true/false, got " + Checker::Kind(kv.second));
            continue;
          }
          p->fixation_options.push_back(kv.first.Scalar() + "=" + kv.second.Scalar());
        }
      }
    }
  }
  auto detector = fixations::MakeDetectorConfig(p->fixation_method, p->fixation_preset, p->fixation_options);
  if (!detector.ok()) {
    std::string m = detector.status().message();
    if (m.rfind("--set ", 0) == 0) m = "options." + m.substr(6);  // the command line's wording
    c.Error(n["fixations"] ? n["fixations"] : n, "pipeline.fixations", m);
  } else
    p->detector = *detector;
  if (const YAML::Node g = n["gaze"];
      g && c.Map(g, "pipeline.gaze", {"method", "eye", "cone_deg", "max_depth_m", "precision_deg"})) {
    std::string method = gaze::ToString(p->gaze.method), eye = "cyclopean";
    if (c.Choice(g, "pipeline.gaze", "method", {"raycast", "vergence", "hybrid"}, &method))
      gaze::ParsePorMethod(method, &p->gaze.method);
    if (c.Choice(g, "pipeline.gaze", "eye", {"cyclopean", "left", "right"}, &eye))
      p->gaze.eye = eye == "left"    ? gaze::RayEye::kLeft
                    : eye == "right" ? gaze::RayEye::kRight
                                     : gaze::RayEye::kCyclopean;
    double cone = 0;
    c.Number(g, "pipeline.gaze", "cone_deg", &cone);
    p->gaze.use_cone = cone > 0, p->gaze.cone.tolerance_deg = cone > 0 ? cone : p->gaze.cone.tolerance_deg;
    c.Number(g, "pipeline.gaze", "max_depth_m", &p->gaze.vergence.max_depth_m);
    c.Number(g, "pipeline.gaze", "precision_deg", &p->gaze.vergence.precision_deg);
    if (std::string e = p->gaze.Check(); !e.empty()) c.Error(g, "pipeline.gaze", e);
  }
  heatmap::BakeOptions& b = p->bake;
  if (const YAML::Node a = n["attention"];
      a && c.Map(a, "pipeline.attention", {"kernel", "theta_deg", "cutoff_sigmas", "along_depth"})) {
    std::string kernel = "gaussian";
    if (c.Choice(a, "pipeline.attention", "kernel", {"gaussian", "cone"}, &kernel))
      b.model.kernel = kernel == "cone" ? heatmap::Kernel::kCone : heatmap::Kernel::kGaussian3d;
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
      k && c.Map(k, "pipeline.baker", {"backend", "visibility", "shadow_map_resolution"})) {
    std::string backend = heatmap::ToString(p->backend);
    if (c.Choice(k, "pipeline.baker", "backend", {"cpu", "gl", "auto"}, &backend))
      heatmap::ParseBackend(backend, &p->backend);
    std::string vis = heatmap::ToString(b.visibility);
    if (c.Choice(k, "pipeline.baker", "visibility", {"exact", "shadowmap", "none"}, &vis))
      heatmap::ParseVisibility(vis, &b.visibility);
    c.Int(k, "pipeline.baker", "shadow_map_resolution", &b.shadow_map_resolution);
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
      col.scale = scale == "percentile" ? heatmap::Scale::kPercentile
                  : scale == "absolute" ? heatmap::Scale::kAbsolute
                                        : heatmap::Scale::kMax;
    c.Number(k, "pipeline.colors", "percentile", &col.percentile);
    c.Number(k, "pipeline.colors", "absolute_s", &col.absolute_s);
    if (std::string e = col.Check(); !e.empty()) c.Error(k, "pipeline.colors", e);
  }
}

void ReadParticipants(const YAML::Node& root, const std::string& dir, Checker& c, Study* s) {
  const YAML::Node ps = root["participants"];
  if (!ps) return c.Error(root, "participants", "missing (required): a list of participants");
  if (!ps.IsSequence() || ps.size() == 0)
    return c.Error(ps, "participants", "expected a list of participants, got " + Checker::Kind(ps));
  std::vector<std::string> formats;
  for (const ingest::FormatInfo& f : ingest::ListFormats()) formats.push_back(f.name);
  std::map<std::string, int> first_line;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const YAML::Node p = ps[i];
    const std::string key = "participants[" + std::to_string(i) + "]";
    if (!c.Map(p, key,
               {"id", "attributes", "recording", "format", "head_poses", "head_fixed", "calibration",
                "calibration_targets", "analysis_start_s", "analysis_end_s", "animation_start_s"}))
      continue;
    Participant part;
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
    if (const YAML::Node a = p["attributes"]) {
      if (!a.IsMap()) {
        c.Error(a, key + ".attributes", "expected a map of name: value, got " + Checker::Kind(a));
      } else {
        for (const auto& kv : a) {
          if (!kv.second.IsScalar()) {
            c.Error(kv.second, key + ".attributes." + kv.first.Scalar(),
                    "expected a text or a number, got " + Checker::Kind(kv.second));
            continue;
          }
          Attribute at{kv.second.Scalar(), std::nullopt};
          double v = 0;
          if (YAML::convert<double>::decode(kv.second, v) && std::isfinite(v)) at.number = v;
          part.attributes[kv.first.Scalar()] = at;
        }
      }
    }
    part.attributes["id"] = Attribute{part.id, std::nullopt};
    c.FilePath(p, key, "recording", dir, &part.recording, true, /*folder=*/true);
    if (c.Text(p, key, "format", &part.format) && !part.format.empty() &&
        std::find(formats.begin(), formats.end(), part.format) == formats.end())
      c.Error(p["format"], key + ".format",
              "unknown format '" + part.format + "' (expected one of: " + Join(formats) + ")" +
                  DidYouMean(part.format, formats));
    c.FilePath(p, key, "head_poses", dir, &part.head_poses);
    c.FilePath(p, key, "calibration", dir, &part.calibration);
    if (c.FilePath(p, key, "calibration_targets", dir, &part.calibration_targets) &&
        !part.calibration.empty() && !part.calibration_targets.empty())
      c.Error(p["calibration_targets"], key + ".calibration_targets",
              "give calibration (a fitted file) or calibration_targets (fit it here), not both");
    c.Number(p, key, "analysis_start_s", &part.analysis_start_s);
    c.Number(p, key, "analysis_end_s", &part.analysis_end_s);
    if (part.analysis_start_s < 0)
      c.Error(p["analysis_start_s"], key + ".analysis_start_s",
              "must be ≥ 0 (seconds from the recording's start)");
    if (p["analysis_end_s"] && !(part.analysis_end_s > part.analysis_start_s))
      c.Error(p["analysis_end_s"], key + ".analysis_end_s", "must be after analysis_start_s");
    c.Bool(p, key, "head_fixed", &part.head_fixed);
    if (part.head_fixed && !part.head_poses.empty())
      c.Error(p["head_fixed"], key + ".head_fixed", "give head_poses or head_fixed, not both");
    c.Number(p, key, "animation_start_s", &part.animation_start_s);
    s->participants.push_back(std::move(part));
  }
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
    if (!pair.IsSequence() || pair.size() != 2 || !pair[0].IsScalar() || !pair[1].IsScalar()) {
      c.Error(pair, key, "expected a pair of subgroup names, [a, b], got " + Checker::Kind(pair));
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
void ReadResourceFolders(const YAML::Node& r, const std::string& dir, Checker& c, std::vector<std::string>* out) {
  const std::string folders = "a folder, or a list of folders";
  c.ScalarOrList(r, "scene.resources", folders, folders, [&](const YAML::Node& x) {
    if (x.Scalar().empty()) return c.Error(x, "scene.resources", "expected " + folders + ", got " + Checker::Kind(x));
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
        {"study", "scene", "participants", "pipeline", "subgroups", "comparisons", "statistics", "outputs"});
  s.name = fs::path(path).stem().string();
  c.Text(root, "", "study", &s.name);
  if (const std::string why = IdProblem(s.name); !why.empty())
    c.Error(root["study"], "study", "'" + Excerpt(s.name, 40) + "' " + why);
  if (const YAML::Node sc = root["scene"]; !sc) {
    c.Error(root, "scene", "missing (required): the scene file and its targets");
  } else if (c.Map(sc, "scene", {"file", "targets", "resources", "registration", "loop_animations"})) {
    c.FilePath(sc, "scene", "file", s.dir, &s.scene, true);
    if (const YAML::Node t = sc["targets"])
      c.ScalarOrList(t, "scene.targets", "a node name pattern", "a pattern or a list of patterns",
                     [&](const YAML::Node& x) { s.targets.push_back(x.Scalar()); });
    if (const YAML::Node r = sc["resources"]) ReadResourceFolders(r, s.dir, c, &s.scene_resources);
    c.FilePath(sc, "scene", "registration", s.dir, &s.registration);
    c.Bool(sc, "scene", "loop_animations", &s.loop_animations);
  }
  ReadParticipants(root, s.dir, c, &s);
  ReadPipeline(root, c, &s.pipeline);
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
      o && c.Map(o, "outputs", {"dir", "renders", "render_width", "render_height", "render_targets"})) {
    std::string dir;
    if (c.Text(o, "outputs", "dir", &dir) && !dir.empty()) s.out = Resolve(s.dir, dir);
    c.Bool(o, "outputs", "renders", &s.renders);
    for (auto [k, v] :
         {std::pair<const char*, int*>{"render_width", &s.render_width}, {"render_height", &s.render_height}})
      if (c.Int(o, "outputs", k, v) && (*v < 16 || *v > 8192))
        c.Error(o[k], std::string("outputs.") + k, "must be 16 to 8192 pixels");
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

Result<Study> LoadStudy(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return NotFound(path + ": cannot open the study file");
  std::stringstream buf;
  buf << f.rdbuf();
  return ParseStudy(buf.str(), path);
}

}  // namespace regard::studies
