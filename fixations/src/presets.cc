#include <charconv>
#include <cstdlib>
#include <map>

#include "regard/fixations/detect.h"

namespace regard::fixations {

const std::vector<Preset>& Presets() {
  static const std::vector<Preset> presets = [] {
    std::vector<Preset> p;
    Preset ivt{"tobii-ivt", "ivt", "Olsen (2012), The Tobii I-VT Fixation Filter: 30 deg/s and the filter's defaults", {}, {}};
    p.push_back(ivt);
    Preset glasses{"tobii-glasses", "ivt", "Tobii Pro Lab's I-VT (Attention) filter for wearables: 100 deg/s", {}, {}};
    glasses.ivt.threshold_deg_s = 100.0;
    p.push_back(glasses);
    Preset pupil{"pupil-3d", "idt", "Pupil Player's 3D dispersion detector defaults: 1.5 deg, 80-220 ms", {}, {}};
    pupil.idt.max_dispersion_deg = 1.5;
    pupil.idt.min_duration_ms = 80.0;
    pupil.idt.max_duration_ms = 220.0;
    p.push_back(pupil);
    Preset vr{"vr-idt", "idt", "Llanes-Jurado et al. (2020), I-DT for VR: 1 deg, 250 ms", {}, {}};
    vr.idt.max_dispersion_deg = 1.0;
    vr.idt.min_duration_ms = 250.0;
    p.push_back(vr);
    Preset salvucci{"salvucci", "idt", "Salvucci & Goldberg (2000): I-DT, 1 deg, 100 ms", {}, {}};
    p.push_back(salvucci);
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
};

std::map<std::string, Field> Fields(IvtOptions* ivt, IdtOptions* idt) {
  return {
      {"gap_fill", {nullptr, &ivt->gap_fill, nullptr}},
      {"max_gap_ms", {&ivt->max_gap_ms, nullptr, nullptr}},
      {"noise_reduction", {nullptr, &ivt->noise_reduction, nullptr}},
      {"median_samples", {nullptr, nullptr, &ivt->median_samples}},
      {"velocity_window_ms", {&ivt->velocity_window_ms, nullptr, nullptr}},
      {"threshold_deg_s", {&ivt->threshold_deg_s, nullptr, nullptr}},
      {"merge", {nullptr, &ivt->merge, nullptr}},
      {"merge_max_gap_ms", {&ivt->merge_max_gap_ms, nullptr, nullptr}},
      {"merge_max_angle_deg", {&ivt->merge_max_angle_deg, nullptr, nullptr}},
      {"discard_short", {nullptr, &ivt->discard_short, nullptr}},
      {"min_fixation_ms", {&ivt->min_fixation_ms, nullptr, nullptr}},
      {"max_dispersion_deg", {&idt->max_dispersion_deg, nullptr, nullptr}},
      {"min_duration_ms", {&idt->min_duration_ms, nullptr, nullptr}},
      {"max_duration_ms", {&idt->max_duration_ms, nullptr, nullptr}},
      {"idt.max_gap_ms", {&idt->max_gap_ms, nullptr, nullptr}},
      {"blinks.loss_blink_min_ms", {&ivt->blinks.loss_blink_min_ms, nullptr, nullptr}},
      {"blinks.loss_blink_max_ms", {&ivt->blinks.loss_blink_max_ms, nullptr, nullptr}},
      {"blinks.margin_ms", {&ivt->blinks.margin_ms, nullptr, nullptr}},
  };
}

}  // namespace

Status SetOption(const std::string& assignment, IvtOptions* ivt, IdtOptions* idt) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return InvalidArgument("--set " + assignment + ": expected KEY=VALUE");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  auto fields = Fields(ivt, idt);
  auto it = fields.find(key);
  if (it == fields.end()) {
    std::string list;
    for (const auto& [k, f] : fields) list += (list.empty() ? "" : ", ") + k;
    return InvalidArgument("--set " + key + ": unknown option (expected one of: " + list + ")");
  }
  const Field& f = it->second;
  if (f.flag) {
    if (value != "true" && value != "false") return InvalidArgument("--set " + key + ": expected true or false, got '" + value + "'");
    *f.flag = value == "true";
  } else {
    char* end = nullptr;
    const double x = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0') return InvalidArgument("--set " + key + ": expected a number, got '" + value + "'");
    if (f.integer) *f.integer = static_cast<int>(x);
    else *f.number = x;
  }
  // Blink options are shared by both detectors.
  idt->blinks = ivt->blinks;
  if (std::string e = ivt->Check(); !e.empty()) return InvalidArgument("--set " + key + ": " + e);
  if (std::string e = idt->Check(); !e.empty()) return InvalidArgument("--set " + key + ": " + e);
  return OkStatus();
}

}  // namespace regard::fixations
