// The generic delimited reader (CSV, TSV, ...) driven by a YAML column mapping; the schema is in
// docs/formats.md and an example is bench/data/andersson2017.format.yaml.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "frames.h"
#include "readers.h"

namespace regard::ingest::detail {
namespace {

enum class TimeUnit { kNs, kUs, kMs, kS, kSample };
enum class Axes { kRub, kRuf, kLuf, kRdf };  // see docs/formats.md

struct MappedEye {
  std::string x, y, pupil;
  std::string origin[3], direction[3];
  bool present = false;
};

struct Mapping {
  std::string file;  // the mapping file, for messages
  char delimiter = ',';
  std::string device = "generic delimited file";
  double rate_hz = kNaN;
  std::string time_column;
  TimeUnit time_unit = TimeUnit::kS;
  MappedEye eyes[kNumEyes];
  PlaneKind plane = PlaneKind::kNone;
  bool zero_xy_is_loss = false;
  std::vector<double> loss_values;
  std::optional<ScreenGeometry> screen;
  std::vector<std::string> labels;
  Axes axes = Axes::kRub;
  double length_scale = 1.0;  // to metres
};

// "mapping.yaml:12: " for a node (yaml-cpp marks are 0-based).
std::string Where(const std::string& file, const YAML::Node& n) {
  return file + ":" + std::to_string(n.Mark().line + 1) + ": ";
}

Status CheckKeys(const std::string& file, const YAML::Node& n, const std::string& path,
                 std::initializer_list<const char*> allowed) {
  if (!n.IsMap()) return ParseError(Where(file, n) + path + ": expected a mapping of keys");
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      return ParseError(Where(file, kv.first) + "unknown key '" + (path.empty() ? "" : path + ".") + key +
                        "' (expected one of: " + list + ")");
    }
  }
  return OkStatus();
}

template <class T>
Status Get(const std::string& file, const YAML::Node& n, const std::string& path, T* out) {
  try {
    *out = n.as<T>();
  } catch (const YAML::Exception&) {
    const char* what = std::is_same_v<T, std::string> ? "a string"
                       : std::is_integral_v<T>        ? "an integer"
                                                      : "a number";
    return ParseError(Where(file, n) + path + ": expected " + what);
  }
  return OkStatus();
}

Status ParseMapping(const std::filesystem::path& mapping_path, Mapping* m) {
  m->file = mapping_path.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(mapping_path.string());
  } catch (const YAML::BadFile&) {
    return NotFound(m->file + ": cannot open the column mapping");
  } catch (const YAML::ParserException& e) {
    return ParseError(m->file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  const std::string& f = m->file;
  REGARD_RETURN_IF_ERROR(CheckKeys(f, root, "",
                                   {"name", "description", "delimiter", "device", "rate_hz", "time", "eyes",
                                    "plane", "loss", "screen", "labels", "axes", "length_unit"}));
  if (auto d = root["delimiter"]) {
    std::string s;
    REGARD_RETURN_IF_ERROR(Get(f, d, "delimiter", &s));
    if (s == "\\t" || s == "tab")
      m->delimiter = '\t';
    else if (s.size() == 1)
      m->delimiter = s[0];
    else
      return ParseError(Where(f, d) + "delimiter: expected one character or \"tab\", got '" + s + "'");
  }
  if (auto d = root["device"]) REGARD_RETURN_IF_ERROR(Get(f, d, "device", &m->device));
  if (auto d = root["rate_hz"]) {
    REGARD_RETURN_IF_ERROR(Get(f, d, "rate_hz", &m->rate_hz));
    if (!(m->rate_hz > 0)) return ParseError(Where(f, d) + "rate_hz: expected a rate > 0");
  }
  YAML::Node time = root["time"];
  if (!time)
    return ParseError(f + ": missing key 'time' (expected time: {column: NAME, unit: s|ms|us|ns|sample})");
  REGARD_RETURN_IF_ERROR(CheckKeys(f, time, "time", {"column", "unit"}));
  if (!time["column"]) return ParseError(Where(f, time) + "time: missing key 'column'");
  REGARD_RETURN_IF_ERROR(Get(f, time["column"], "time.column", &m->time_column));
  if (auto u = time["unit"]) {
    std::string s;
    REGARD_RETURN_IF_ERROR(Get(f, u, "time.unit", &s));
    if (s == "ns")
      m->time_unit = TimeUnit::kNs;
    else if (s == "us")
      m->time_unit = TimeUnit::kUs;
    else if (s == "ms")
      m->time_unit = TimeUnit::kMs;
    else if (s == "s")
      m->time_unit = TimeUnit::kS;
    else if (s == "sample")
      m->time_unit = TimeUnit::kSample;
    else
      return ParseError(Where(f, u) + "time.unit: expected s, ms, us, ns or sample, got '" + s + "'");
  }
  if (m->time_unit == TimeUnit::kSample && std::isnan(m->rate_hz))
    return ParseError(Where(f, time) + "time.unit 'sample' needs rate_hz");
  if (auto p = root["plane"]) {
    std::string s;
    REGARD_RETURN_IF_ERROR(Get(f, p, "plane", &s));
    if (s == "screen_pixels")
      m->plane = PlaneKind::kScreenPixels;
    else if (s == "degrees")
      m->plane = PlaneKind::kDegrees;
    else if (s == "scene_normalized")
      m->plane = PlaneKind::kSceneImageNormalized;
    else if (s == "scene_pixels")
      m->plane = PlaneKind::kSceneImagePixels;
    else
      return ParseError(Where(f, p) +
                        "plane: expected screen_pixels, degrees, scene_normalized or scene_pixels, got '" +
                        s + "'");
  }
  if (auto a = root["axes"]) {
    std::string s;
    REGARD_RETURN_IF_ERROR(Get(f, a, "axes", &s));
    if (s == "rub")
      m->axes = Axes::kRub;
    else if (s == "ruf")
      m->axes = Axes::kRuf;
    else if (s == "luf")
      m->axes = Axes::kLuf;
    else if (s == "rdf")
      m->axes = Axes::kRdf;
    else
      return ParseError(Where(f, a) + "axes: expected rub, ruf, luf or rdf, got '" + s + "'");
  }
  if (auto u = root["length_unit"]) {
    std::string s;
    REGARD_RETURN_IF_ERROR(Get(f, u, "length_unit", &s));
    if (s == "m")
      m->length_scale = 1.0;
    else if (s == "mm")
      m->length_scale = 1e-3;
    else if (s == "cm")
      m->length_scale = 1e-2;
    else
      return ParseError(Where(f, u) + "length_unit: expected m, cm or mm, got '" + s + "'");
  }
  YAML::Node eyes = root["eyes"];
  if (!eyes)
    return ParseError(f +
                      ": missing key 'eyes' (expected eyes: {left|right|combined: {x: COLUMN, y: COLUMN}})");
  REGARD_RETURN_IF_ERROR(CheckKeys(f, eyes, "eyes", {"left", "right", "combined"}));
  for (const auto& kv : eyes) {
    const std::string name = kv.first.as<std::string>();
    const int e = name == "left" ? 0 : name == "right" ? 1 : 2;
    const std::string path = "eyes." + name;
    REGARD_RETURN_IF_ERROR(CheckKeys(f, kv.second, path, {"x", "y", "pupil", "origin", "direction"}));
    MappedEye& ec = m->eyes[e];
    ec.present = true;
    if (auto n = kv.second["x"]) REGARD_RETURN_IF_ERROR(Get(f, n, path + ".x", &ec.x));
    if (auto n = kv.second["y"]) REGARD_RETURN_IF_ERROR(Get(f, n, path + ".y", &ec.y));
    if (auto n = kv.second["pupil"]) REGARD_RETURN_IF_ERROR(Get(f, n, path + ".pupil", &ec.pupil));
    for (const char* vec : {"origin", "direction"}) {
      YAML::Node n = kv.second[vec];
      if (!n) continue;
      if (!n.IsSequence() || n.size() != 3)
        return ParseError(Where(f, n) + path + "." + vec + ": expected a list of 3 column names");
      for (std::size_t k = 0; k < 3; ++k)
        REGARD_RETURN_IF_ERROR(
            Get(f, n[k], path + "." + vec, std::string(vec) == "origin" ? &ec.origin[k] : &ec.direction[k]));
    }
    if (ec.x.empty() != ec.y.empty())
      return ParseError(Where(f, kv.second) + path + ": give both x and y, or neither");
    if (ec.x.empty() && ec.direction[0].empty())
      return ParseError(Where(f, kv.second) + path + ": expected x/y columns or a direction");
    if (!ec.x.empty() && m->plane == PlaneKind::kNone)
      return ParseError(Where(f, kv.second) + path +
                        ": x/y columns need 'plane' (screen_pixels, degrees, ...)");
  }
  if (auto l = root["loss"]) {
    REGARD_RETURN_IF_ERROR(CheckKeys(f, l, "loss", {"zero_xy", "values"}));
    if (auto z = l["zero_xy"]) REGARD_RETURN_IF_ERROR(Get(f, z, "loss.zero_xy", &m->zero_xy_is_loss));
    if (auto v = l["values"]) REGARD_RETURN_IF_ERROR(Get(f, v, "loss.values", &m->loss_values));
  }
  if (auto s = root["screen"]) {
    REGARD_RETURN_IF_ERROR(
        CheckKeys(f, s, "screen", {"width_m", "height_m", "width_px", "height_px", "distance_m"}));
    ScreenGeometry g;
    for (auto [key, dst] :
         {std::pair{"width_m", &g.width_m}, {"height_m", &g.height_m}, {"distance_m", &g.distance_m}}) {
      if (!s[key]) return ParseError(Where(f, s) + "screen: missing key '" + key + "'");
      REGARD_RETURN_IF_ERROR(Get(f, s[key], std::string("screen.") + key, dst));
    }
    for (auto [key, dst] : {std::pair{"width_px", &g.width_px}, {"height_px", &g.height_px}}) {
      if (!s[key]) return ParseError(Where(f, s) + "screen: missing key '" + key + "'");
      REGARD_RETURN_IF_ERROR(Get(f, s[key], std::string("screen.") + key, dst));
    }
    if (!g.valid()) return ParseError(Where(f, s) + "screen: every size and the distance must be > 0");
    m->screen = g;
  }
  if (auto l = root["labels"]) REGARD_RETURN_IF_ERROR(Get(f, l, "labels", &m->labels));
  return OkStatus();
}

Vec3f ToHead(Axes axes, double x, double y, double z, double scale) {
  switch (axes) {
    case Axes::kRub:
      return Vec3f(Vec3d(x, y, z) * scale);
    case Axes::kRuf:
      return Vec3f(FromUnity(x, y, z) * scale);
    case Axes::kLuf:
      return FromLeftUpForward(x, y, z, scale);
    case Axes::kRdf:
      return FromRightDownForward(x, y, z, scale);
  }
  return kNaN3f;
}

}  // namespace

Status ReadDelimited(LineReader& in, ReadContext& ctx, Recording* out) {
  if (ctx.options.mapping_file.empty())
    return InvalidArgument(
        in.name() +
        ": the delimited format needs a column mapping (--mapping FILE.yaml; see docs/formats.md)");
  Mapping m;
  REGARD_RETURN_IF_ERROR(ParseMapping(ctx.options.mapping_file, &m));
  RecordingInfo& info = out->info;
  info.device = m.device;
  info.clock = "as mapped by " + m.file;
  info.declared_rate_hz = m.rate_hz;
  info.plane = m.plane;
  info.screen = m.screen ? m.screen : ctx.options.screen;
  info.head_frame =
      m.plane == PlaneKind::kScreenPixels ? "eye on the screen's normal through its centre" : "as mapped";
  info.conversions = {"columns mapped by " + m.file};
  for (int e = 0; e < kNumEyes; ++e) {
    const MappedEye& ec = m.eyes[e];
    if (!ec.present) continue;
    unsigned fields = 0;
    if (!ec.x.empty()) fields |= field::kPlane;
    if (!ec.x.empty() && (m.plane == PlaneKind::kDegrees || m.plane == PlaneKind::kScreenPixels))
      fields |= field::kDirection;
    if (!ec.direction[0].empty()) fields |= field::kDirection;
    if (!ec.origin[0].empty()) fields |= field::kOrigin;
    if (!ec.pupil.empty()) fields |= field::kPupil;
    out->samples.Configure(static_cast<Eye>(e), fields);
  }
  const bool pixel_directions = m.plane == PlaneKind::kScreenPixels && info.screen && info.screen->valid();
  if (pixel_directions)
    info.conversions.push_back("screen pixels -> head-frame directions with the mapped screen geometry");
  if (m.plane == PlaneKind::kDegrees)
    info.conversions.push_back("degrees (azimuth, elevation) -> head-frame directions");
  if (m.zero_xy_is_loss) info.conversions.push_back("(0, 0) -> loss");
  const std::set<double> loss_values(m.loss_values.begin(), m.loss_values.end());

  struct EyeIdx {
    int x = -1, y = -1, pupil = -1, origin[3] = {-1, -1, -1}, direction[3] = {-1, -1, -1};
  } idx[kNumEyes];
  int t = -1;
  std::vector<int> label_cols;
  std::vector<LabelBuilder> labels;
  for (const std::string& l : m.labels) labels.emplace_back(l);
  auto header = [&](const Columns& h) -> Status {
    auto find = [&](const std::string& name, const std::string& key, int* out_col) -> Status {
      if (name.empty()) return OkStatus();
      *out_col = h.Find(name);
      if (*out_col < 0)
        return ParseError(At(in.name(), 1) + "missing column '" + name + "' named by " + m.file + " (" + key +
                          ")");
      return OkStatus();
    };
    REGARD_RETURN_IF_ERROR(find(m.time_column, "time.column", &t));
    for (int e = 0; e < kNumEyes; ++e) {
      const std::string p = std::string("eyes.") + ToString(static_cast<Eye>(e));
      REGARD_RETURN_IF_ERROR(find(m.eyes[e].x, p + ".x", &idx[e].x));
      REGARD_RETURN_IF_ERROR(find(m.eyes[e].y, p + ".y", &idx[e].y));
      REGARD_RETURN_IF_ERROR(find(m.eyes[e].pupil, p + ".pupil", &idx[e].pupil));
      for (int k = 0; k < 3; ++k) {
        REGARD_RETURN_IF_ERROR(find(m.eyes[e].origin[k], p + ".origin", &idx[e].origin[k]));
        REGARD_RETURN_IF_ERROR(find(m.eyes[e].direction[k], p + ".direction", &idx[e].direction[k]));
      }
    }
    for (const std::string& l : m.labels) {
      label_cols.push_back(-1);
      REGARD_RETURN_IF_ERROR(find(l, "labels", &label_cols.back()));
    }
    return OkStatus();
  };
  const double sample_ns = 1e9 / m.rate_hz;
  const double unit_ns = m.time_unit == TimeUnit::kNs   ? 1.0
                         : m.time_unit == TimeUnit::kUs ? 1e3
                         : m.time_unit == TimeUnit::kMs ? 1e6
                         : m.time_unit == TimeUnit::kS  ? 1e9
                                                        : sample_ns;
  Columns c;
  auto parse_row = [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
    Row r(f, c);
    GazeSample s;
    s.time = r.RequiredTime(t, unit_ns);
    for (int e = 0; e < kNumEyes; ++e) {
      if (!m.eyes[e].present) continue;
      EyeSample& eye = s.eyes[static_cast<std::size_t>(e)];
      const EyeIdx& ix = idx[e];
      eye.pupil = static_cast<float>(r.Number(ix.pupil));
      bool ok = true;
      if (ix.x >= 0) {
        const double x = r.Number(ix.x), y = r.Number(ix.y);
        eye.plane = Vec2f(static_cast<float>(x), static_cast<float>(y));
        ok = std::isfinite(x) && std::isfinite(y) && !(m.zero_xy_is_loss && x == 0 && y == 0) &&
             !loss_values.count(x) && !loss_values.count(y);
        if (ok && pixel_directions) eye.direction = ScreenPixelToDirection(*info.screen, eye.plane);
        if (ok && m.plane == PlaneKind::kDegrees) eye.direction = AzimuthElevationToDirection(x, y);
      }
      if (ix.direction[0] >= 0) {
        ok = ok && SetDirection(&eye, ToHead(m.axes, r.Number(ix.direction[0]), r.Number(ix.direction[1]),
                                             r.Number(ix.direction[2]), 1.0));
        if (ix.origin[0] >= 0)
          eye.origin = ToHead(m.axes, r.Number(ix.origin[0]), r.Number(ix.origin[1]), r.Number(ix.origin[2]),
                              m.length_scale);
      }
      eye.status = ok ? SampleStatus::kValid : SampleStatus::kLoss;
    }
    if (!r.ok()) return r.error();
    for (std::size_t k = 0; k < labels.size(); ++k) labels[k].Add(Trim(r.Text(label_cols[k])));
    out->samples.Append(s);
    return "";
  };
  REGARD_RETURN_IF_ERROR(
      ForEachRow(in, m.delimiter, ctx.options, "rows as mapped by " + m.file, &c, &info, header, parse_row));
  for (LabelBuilder& l : labels) out->labels.push_back(l.Take());
  return OkStatus();
}

}  // namespace regard::ingest::detail
