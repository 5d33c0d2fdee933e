#include <charconv>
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
    add("remodnav", "adaptive",
        "Dar, Wagner & Hanke (2021), REMoDNaV's defaults: adaptive saccade thresholds (noise factor 5, "
        "1 s context), PSO within 40 ms, pursuit above 2 deg/s (its slow speed over 200 ms)");
    AdaptiveOptions& nh =
        add("nh2010", "adaptive",
            "Nystrom & Holmqvist (2010): peak threshold mean + 6 SD of the velocities below it, onset mean + "
            "3 SD, glissades within 40 ms, no pursuit")
            .adaptive;
    nh.robust = false;
    nh.noise_factor = 3.0;
    nh.start_threshold_deg_s = 100.0;
    nh.context_ms = 0.0;
    nh.median_ms = 0.0;
    nh.pursuit_threshold_deg_s = 0.0;
    // Chosen on the Andersson et al. (2017) development files (bench/andersson2017/evaluate):
    // the in-sample best of a grid, whose leave-one-participant-out figure docs/accuracy.md gives.
    AdaptiveOptions& still = add("adaptive-static", "adaptive",
                                 "adaptive (REMoDNaV's flow) for static stimuli: noise factor 6, no pursuit; "
                                 "chosen on the Andersson et al. (2017) pictures (docs/accuracy.md)")
                                 .adaptive;
    still.noise_factor = 6.0;
    still.median_ms = 0.0;
    still.pursuit_threshold_deg_s = 0.0;
    AdaptiveOptions& targets =
        add("adaptive-moving", "adaptive",
            "adaptive (REMoDNaV's flow) for moving stimuli: noise factor 5, pursuit above 1.5 deg/s "
            "or half the recording's pursuit speed, over 400 ms; chosen on the Andersson et al. "
            "(2017) dots (docs/accuracy.md)")
            .adaptive;
    targets.median_ms = 0.0;
    targets.pursuit_threshold_deg_s = 1.5;
    targets.pursuit_relative = 0.5;
    targets.pursuit_window_ms = 400.0;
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
  } else if (c->method == "adaptive") {
    AdaptiveOptions& o = c->adaptive;
    f["gap_fill"] = {nullptr, &o.gap_fill, nullptr};
    f["spike_filter"] = {nullptr, &o.spike_filter, nullptr};
    f["robust"] = {nullptr, &o.robust, nullptr};
    for (auto [key, field] : {std::pair<const char*, double*>{"max_gap_ms", &o.max_gap_ms},
                              {"smoothing_ms", &o.smoothing_ms},
                              {"median_ms", &o.median_ms},
                              {"max_velocity_deg_s", &o.max_velocity_deg_s},
                              {"start_threshold_deg_s", &o.start_threshold_deg_s},
                              {"noise_factor", &o.noise_factor},
                              {"context_ms", &o.context_ms},
                              {"max_saccade_rate_hz", &o.max_saccade_rate_hz},
                              {"min_saccade_ms", &o.min_saccade_ms},
                              {"min_intersaccade_ms", &o.min_intersaccade_ms},
                              {"max_pso_ms", &o.max_pso_ms},
                              {"min_fixation_ms", &o.min_fixation_ms},
                              {"pursuit_threshold_deg_s", &o.pursuit_threshold_deg_s},
                              {"min_pursuit_ms", &o.min_pursuit_ms},
                              {"pursuit_window_ms", &o.pursuit_window_ms},
                              {"pursuit_border", &o.pursuit_border},
                              {"pursuit_relative", &o.pursuit_relative}})
      f[key] = {field, nullptr, nullptr};
    AddBlinks(&o.blinks, &f);
  }
  return f;
}

std::string CheckConfig(const DetectorConfig& c) {
  if (c.method == "ivt") return c.ivt.Check();
  if (c.method == "idt") return c.idt.Check();
  if (c.method == "ivdt") return c.ivdt.Check();
  if (c.method == "adaptive") return c.adaptive.Check();
  return "";
}

std::string Shortest(double v) {
  char b[32];
  auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

}  // namespace

std::vector<std::pair<std::string, std::string>> OptionValues(const DetectorConfig& config) {
  DetectorConfig c = config;
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [key, f] : Fields(&c)) {
    std::string v = f.dispersion ? DispersionName(*f.dispersion)
                    : f.flag     ? (*f.flag ? "true" : "false")
                    : f.integer  ? std::to_string(*f.integer)
                                 : Shortest(*f.number);
    out.emplace_back(key, std::move(v));
  }
  return out;
}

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
  if (c.method != "ivt" && c.method != "idt" && c.method != "ivdt" && c.method != "adaptive" &&
      c.method != "dwell")
    return InvalidArgument("--method " + c.method + ": expected ivt, idt, ivdt, adaptive or dwell");
  for (const std::string& a : assignments) REGARD_RETURN_IF_ERROR(SetOption(a, &c));
  return c;
}

Result<Detection> Detect(const Recording& recording, const DetectorConfig& c) {
  REGARD_ASSIGN_OR_RETURN(GazeAngles angles, ComputeGazeAngles(recording, c.angles));
  if (c.method == "ivt") return DetectIvt(angles, recording, c.ivt);
  if (c.method == "idt") return DetectIdt(angles, recording, c.idt);
  if (c.method == "ivdt") return DetectIvdt(angles, recording, c.ivdt);
  if (c.method == "adaptive") return DetectAdaptive(angles, recording, c.adaptive);
  return Dwell(angles, recording);
}

}  // namespace regard::fixations
