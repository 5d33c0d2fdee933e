#include <cstdlib>
#include <map>

#include "regard/fixations/detect.h"

namespace regard::fixations {

const std::vector<Preset>& Presets() {
  static const std::vector<Preset> presets = [] {
    std::vector<Preset> p;
    auto add = [&](const char* name, const char* method, const char* source) -> DetectorConfig& {
      p.push_back({name, source, {}});
      p.back().config.method = method;
      p.back().config.preset = name;
      return p.back().config;
    };
    add("tobii-ivt", "ivt",
        "Olsen (2012), The Tobii I-VT Fixation Filter: 30 deg/s and the filter's defaults");
    add("tobii-glasses", "ivt", "Tobii Pro Lab's I-VT (Attention) filter for wearables: 100 deg/s")
        .ivt.threshold_deg_s = 100.0;
    IdtOptions& pupil =
        add("pupil-3d", "idt", "Pupil Player's 3D dispersion detector defaults: 1.5 deg, 80-220 ms").idt;
    pupil.max_dispersion_deg = 1.5;
    pupil.min_duration_ms = 80.0;
    pupil.max_duration_ms = 220.0;
    pupil.dispersion = Dispersion::kMaxAngle;  // Pupil: the largest cosine distance of 3D gaze pairs
    IdtOptions& vr = add("vr-idt", "idt", "Llanes-Jurado et al. (2020), I-DT for VR: 1 deg, 250 ms").idt;
    vr.max_dispersion_deg = 1.0;
    vr.min_duration_ms = 250.0;
    add("salvucci", "idt", "Salvucci & Goldberg (2000): I-DT, 1 deg, 100 ms");
    add("ivdt", "ivdt",
        "Komogortsev & Karpov (2013), I-VDT: 70 deg/s, 1.35 deg, 110 ms; the rest is smooth pursuit");
    IvdtOptions& moving =
        add("ivdt-pursuit", "ivdt",
            "I-VDT tuned on the Andersson et al. (2017) development dots (docs/accuracy.md): "
            "50 deg/s, 1 deg, 150 ms")
            .ivdt;
    moving.saccade_threshold_deg_s = 50.0;
    moving.idt.max_dispersion_deg = 1.0;
    moving.idt.min_duration_ms = 150.0;
    return p;
  }();
  return presets;
}

Result<Preset> FindPreset(const std::string& name) {
  std::string list;
  for (const Preset& p : Presets()) {
    if (p.name == name) return p;
    list += (list.empty() ? "" : ", ") + p.name;
  }
  return InvalidArgument("preset: unknown preset '" + name + "' (expected one of: " + list + ")");
}

namespace {

struct Field {
  double* number = nullptr;
  bool* flag = nullptr;
  int* integer = nullptr;
  Dispersion* dispersion = nullptr;
};

void AddBlinks(BlinkOptions* b, std::map<std::string, Field>* f) {
  (*f)["blinks.loss_blink_min_ms"] = {&b->loss_blink_min_ms, nullptr, nullptr};
  (*f)["blinks.loss_blink_max_ms"] = {&b->loss_blink_max_ms, nullptr, nullptr};
  (*f)["blinks.margin_ms"] = {&b->margin_ms, nullptr, nullptr};
}

void AddPreprocessing(IvtOptions* o, std::map<std::string, Field>* f) {
  (*f)["gap_fill"] = {nullptr, &o->gap_fill, nullptr};
  (*f)["max_gap_ms"] = {&o->max_gap_ms, nullptr, nullptr};
  (*f)["noise_reduction"] = {nullptr, &o->noise_reduction, nullptr};
  (*f)["median_samples"] = {nullptr, nullptr, &o->median_samples};
  (*f)["velocity_window_ms"] = {&o->velocity_window_ms, nullptr, nullptr};
  AddBlinks(&o->blinks, f);
}

void AddDispersion(IdtOptions* o, std::map<std::string, Field>* f) {
  (*f)["max_dispersion_deg"] = {&o->max_dispersion_deg, nullptr, nullptr};
  (*f)["min_duration_ms"] = {&o->min_duration_ms, nullptr, nullptr};
  (*f)["max_duration_ms"] = {&o->max_duration_ms, nullptr, nullptr};
  (*f)["dispersion"] = {nullptr, nullptr, nullptr, &o->dispersion};
}

// The keys of the configured method, each pointing at its field.
std::map<std::string, Field> Fields(DetectorConfig* c) {
  std::map<std::string, Field> f;
  if (c->method == "ivt") {
    IvtOptions& o = c->ivt;
    AddPreprocessing(&o, &f);
    f["threshold_deg_s"] = {&o.threshold_deg_s, nullptr, nullptr};
    f["merge"] = {nullptr, &o.merge, nullptr};
    f["merge_max_gap_ms"] = {&o.merge_max_gap_ms, nullptr, nullptr};
    f["merge_max_angle_deg"] = {&o.merge_max_angle_deg, nullptr, nullptr};
    f["discard_short"] = {nullptr, &o.discard_short, nullptr};
    f["min_fixation_ms"] = {&o.min_fixation_ms, nullptr, nullptr};
  } else if (c->method == "idt") {
    AddDispersion(&c->idt, &f);
    f["max_gap_ms"] = {&c->idt.max_gap_ms, nullptr, nullptr};
    AddBlinks(&c->idt.blinks, &f);
  } else if (c->method == "ivdt") {
    AddPreprocessing(&c->ivdt.ivt, &f);
    AddDispersion(&c->ivdt.idt, &f);
    f["saccade_threshold_deg_s"] = {&c->ivdt.saccade_threshold_deg_s, nullptr, nullptr};
    f["min_pursuit_ms"] = {&c->ivdt.min_pursuit_ms, nullptr, nullptr};
  }
  return f;
}

std::string CheckConfig(const DetectorConfig& c) {
  if (c.method == "ivt") return c.ivt.Check();
  if (c.method == "idt") return c.idt.Check();
  if (c.method == "ivdt") return c.ivdt.Check();
  return "";
}

}  // namespace

Status SetOption(const std::string& assignment, DetectorConfig* c) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return InvalidArgument("--set " + assignment + ": expected KEY=VALUE");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  auto fields = Fields(c);
  auto it = fields.find(key);
  if (it == fields.end()) {
    std::string list;
    for (const auto& [k, f] : fields) list += (list.empty() ? "" : ", ") + k;
    return InvalidArgument("--set " + key + ": unknown option for " + c->method +
                           " (expected one of: " + list + ")");
  }
  const Field& f = it->second;
  if (f.dispersion) {
    if (!ParseDispersion(value, f.dispersion))
      return InvalidArgument("--set " + key + ": expected ranges or max-angle, got '" + value + "'");
  } else if (f.flag) {
    if (value != "true" && value != "false")
      return InvalidArgument("--set " + key + ": expected true or false, got '" + value + "'");
    *f.flag = value == "true";
  } else {
    char* end = nullptr;
    const double x = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0')
      return InvalidArgument("--set " + key + ": expected a number, got '" + value + "'");
    if (f.integer) {
      *f.integer = static_cast<int>(x);
    } else {
      *f.number = x;
    }
  }
  if (std::string e = CheckConfig(*c); !e.empty()) return InvalidArgument("--set " + key + ": " + e);
  return OkStatus();
}

Result<DetectorConfig> MakeDetectorConfig(const std::string& method, const std::string& preset,
                                          const std::vector<std::string>& assignments) {
  DetectorConfig c;
  if (!preset.empty()) {
    REGARD_ASSIGN_OR_RETURN(Preset p, FindPreset(preset));
    c = p.config;
    if (!method.empty() && method != c.method)
      return InvalidArgument("--method " + method + ": preset '" + preset + "' is an " + c.method +
                             " preset");
  } else if (!method.empty()) {
    c.method = method;
  }
  if (c.method != "ivt" && c.method != "idt" && c.method != "ivdt" && c.method != "dwell")
    return InvalidArgument("--method " + c.method + ": expected ivt, idt, ivdt or dwell");
  for (const std::string& a : assignments) REGARD_RETURN_IF_ERROR(SetOption(a, &c));
  return c;
}

Result<Detection> Detect(const Recording& recording, const DetectorConfig& c) {
  REGARD_ASSIGN_OR_RETURN(GazeAngles angles, ComputeGazeAngles(recording, c.angles));
  if (c.method == "ivt") return DetectIvt(angles, recording, c.ivt);
  if (c.method == "idt") return DetectIdt(angles, recording, c.idt);
  if (c.method == "ivdt") return DetectIvdt(angles, recording, c.ivdt);
  return Dwell(angles, recording);
}

}  // namespace regard::fixations
