// regard events: detect viewing events and write them as events.tsv with a JSON sidecar.
// regard agreement: compare a detector with human labels or the vendor's own events.
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "progress.h"
#include "reader_options.h"
#include "regard/core/events_tsv.h"
#include "regard/core/files.h"
#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"
#include "regard/ingest/ingest.h"

namespace regard::app {
namespace {

using nlohmann::json;
namespace fx = regard::fixations;

struct DetectorArgs {
  std::string method, preset, frame, eyes = "mean";
  std::vector<std::string> sets;
  bool ignore_vendor_blinks = false;
};

void AddDetectorOptions(CLI::App* cmd, DetectorArgs* a) {
  cmd->add_option("--method", a->method,
                  "ivt, idt, ivdt (labels smooth pursuit), adaptive (thresholds from each recording's noise; "
                  "PSO and pursuit) or dwell (default: the preset's, else ivt)")
      ->check(CLI::IsMember({"ivt", "idt", "ivdt", "adaptive", "dwell"}));
  cmd->add_option(
      "--preset", a->preset,
      "tobii-ivt, tobii-glasses, pupil-3d, vr-idt, salvucci, ivdt, ivdt-pursuit, remodnav, nh2010, "
      "adaptive-static (recommended for pictures) or adaptive-moving (for moving targets; "
      "docs/fixations.md)");
  cmd->add_option("--set", a->sets, "override one option, KEY=VALUE (repeatable; e.g. threshold_deg_s=50)");
  cmd->add_option("--frame", a->frame, "head or world (default: world when the recording has head poses)")
      ->check(CLI::IsMember({"head", "world"}));
  cmd->add_option("--eyes", a->eyes, "mean (of the valid eyes), left, right or combined")
      ->check(CLI::IsMember({"mean", "left", "right", "combined"}))
      ->capture_default_str();
  cmd->add_flag("--ignore-vendor-blinks", a->ignore_vendor_blinks,
                "do not treat samples inside the vendor's blink events as blinks");
}

Result<fx::DetectorConfig> Config(const DetectorArgs& a) {
  REGARD_ASSIGN_OR_RETURN(fx::DetectorConfig c, fx::MakeDetectorConfig(a.method, a.preset, a.sets));
  if (a.frame == "head") c.angles.frame = GazeFrame::kHead;
  if (a.frame == "world") c.angles.frame = GazeFrame::kWorld;
  c.angles.vendor_blinks = !a.ignore_vendor_blinks;
  c.angles.eyes = a.eyes == "left"       ? fx::EyeChoice::kLeft
                  : a.eyes == "right"    ? fx::EyeChoice::kRight
                  : a.eyes == "combined" ? fx::EyeChoice::kCombined
                                         : fx::EyeChoice::kMean;
  return c;
}

json OptionsJson(const fx::DetectorConfig& c) {
  json j = {{"method", c.method},
            {"preset", c.preset},
            {"vendor_blinks", c.angles.vendor_blinks},
            {"eyes", c.angles.eyes == fx::EyeChoice::kMean    ? "mean"
                     : c.angles.eyes == fx::EyeChoice::kLeft  ? "left"
                     : c.angles.eyes == fx::EyeChoice::kRight ? "right"
                                                              : "combined"}};
  // Every option of the method, typed; "blinks.margin_ms" nests as blinks: {margin_ms}.
  json options = json::object();
  for (const auto& [key, text] : fx::OptionValues(c)) {
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    const json value = text == "true"    ? json(true)
                       : text == "false" ? json(false)
                       : *end == '\0'    ? json(x)
                                         : json(text);
    const auto dot = key.find('.');
    if (dot == std::string::npos) {
      options[key] = value;
    } else {
      options[key.substr(0, dot)][key.substr(dot + 1)] = value;
    }
  }
  if (!options.empty()) j["options"] = options;
  return j;
}

Status WriteTextAtomically(const std::string& text, const std::string& path) {
  return WriteFileAtomically(path, text);
}

// What both commands start with: the detector setting, the recording, and its detection.
struct Detected {
  fx::DetectorConfig config;
  Recording recording;
  fx::Detection detection;
};

Result<Detected> ReadAndDetect(const ReaderArgs& reader, const DetectorArgs& detector) {
  Detected d;
  REGARD_ASSIGN_OR_RETURN(d.config, Config(detector));
  ProgressLine progress;
  REGARD_ASSIGN_OR_RETURN(d.recording, reader.Read(reader.file, &progress));
  progress.Step("detecting events in " + std::to_string(d.recording.samples.size()) + " samples");
  REGARD_ASSIGN_OR_RETURN(d.detection, fx::Detect(d.recording, d.config));
  return d;
}

}  // namespace

void AddEvents(CLI::App& app) {
  struct Args {
    ReaderArgs reader;
    DetectorArgs detector;
    std::string out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "events", "Detect fixations, saccades and blinks; write events.tsv and its JSON sidecar");
  AddReaderOptions(cmd, &args->reader);
  AddDetectorOptions(cmd, &args->detector);
  cmd->add_option("--out", args->out, "the events.tsv to write (the sidecar goes beside it, .json)")
      ->required();
  cmd->callback([args] {
    auto run = ReadAndDetect(args->reader, args->detector);
    if (!run.ok()) return void(g_exit_code = Fail("events", run.status()));
    const fx::DetectorConfig* config = &run->config;
    const Recording* rec = &run->recording;
    const fx::Detection* det = &run->detection;
    const Timestamp t0 = rec->samples.empty() ? 0 : rec->samples.time().front();
    if (Status s = WriteEventsTsv(det->events, t0, args->out); !s.ok())
      return void(g_exit_code = Fail("events", s));
    std::array<std::int64_t, kNumEventKinds> counts{};
    double fix_ms = 0;
    for (const ViewingEvent& e : det->events) {
      ++counts[static_cast<std::size_t>(e.type)];
      if (e.type == EventKind::kFixation) fix_ms += ToMilliseconds(e.duration);
    }
    json side = OptionsJson(*config);
    side["regard_version"] = REGARD_VERSION;
    side["input"] = rec->info.source_file;
    side["format"] = rec->info.format;
    side["frame"] = det->events.empty() ? "n/a" : ToString(det->events.front().frame);
    side["recording_start_ns"] = t0;
    side["samples"] = rec->samples.size();
    side["warnings"] = det->warnings;
    side["counts"] = {{"fixation", counts[0]},
                      {"saccade", counts[1]},
                      {"blink", counts[2]},
                      {"pursuit", counts[3]},
                      {"pso", counts[4]}};
    side["columns"] = {
        {"onset", {{"Description", "seconds from the recording's first sample"}, {"Units", "s"}}},
        {"duration", {{"Units", "s"}}},
        {"first_sample", {{"Description", "0-based index of the first sample, inclusive"}}},
        {"last_sample", {{"Description", "0-based index of the last sample, inclusive"}}}};
    std::string json_path = args->out;
    if (json_path.size() > 4 && json_path.ends_with(".tsv")) json_path.resize(json_path.size() - 4);
    json_path += ".json";
    if (Status s = WriteTextAtomically(side.dump(2) + "\n", json_path); !s.ok())
      return void(g_exit_code = Fail("events", s));
    std::cout << "wrote " << args->out << ": " << counts[0] << " fixations";
    if (counts[0] > 0)
      std::cout << " (mean " << std::lround(fix_ms / static_cast<double>(counts[0])) << " ms)";
    std::cout << ", " << counts[1] << " saccades, ";
    if (counts[4] > 0) std::cout << counts[4] << " post-saccadic oscillations, ";
    if (counts[3] > 0) std::cout << counts[3] << " pursuits, ";
    std::cout << counts[2] << " blinks; options in " << json_path << "\n";
    for (const std::string& w : det->warnings) std::cout << "warning: " << w << "\n";
  });
}

void AddAgreement(CLI::App& app) {
  struct Args {
    ReaderArgs reader;
    DetectorArgs detector;
    std::string labels, events;
    bool vendor = false, json_out = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "agreement", "Compare a detector with human labels (sample kappa, event F1 after Hooge et al. 2018)");
  AddReaderOptions(cmd, &args->reader);
  AddDetectorOptions(cmd, &args->detector);
  cmd->add_option(
      "--labels", args->labels,
      "reference: the per-sample label column (Andersson et al. 2017 coding: 1 fixation, 2 saccade, "
      "3 PSO, 4 pursuit, 5 blink)");
  cmd->add_flag("--vendor", args->vendor,
                "reference: the vendor's own fixation events (EyeLink EFIX, Pupil fixations)");
  cmd->add_option("--events", args->events,
                  "reference: an events.tsv of this recording (a coder's, or another setting's)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", args->json_out, "print the figures as JSON");
  cmd->callback([args] {
    if (int(!args->labels.empty()) + int(args->vendor) + int(!args->events.empty()) != 1)
      return void(g_exit_code =
                      Fail("agreement",
                           InvalidArgument("give one reference: --labels NAME, --vendor or --events FILE")));
    auto run = ReadAndDetect(args->reader, args->detector);
    if (!run.ok()) return void(g_exit_code = Fail("agreement", run.status()));
    const fx::DetectorConfig* config = &run->config;
    const Recording* rec = &run->recording;
    const fx::Detection* det = &run->detection;
    Result<fx::AgreementReference> reference = InvalidArgument("no reference");
    if (!args->events.empty()) {
      auto read = ReadEventsTsv(args->events);
      if (!read.ok()) return void(g_exit_code = Fail("agreement", read.status()));
      reference = fx::EventsReference(*rec, std::move(*read), args->events);
    } else if (args->vendor) {
      reference = fx::VendorReference(*rec);
    } else {
      reference = fx::LabelReference(*rec, args->labels);
    }
    if (!reference.ok()) return void(g_exit_code = Fail("agreement", reference.status()));
    json out = {{"input", rec->info.source_file},
                {"samples", reference->labels.size()},
                {"detector", OptionsJson(*config)}};
    auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    for (const fx::ClassAgreement& a : fx::Agree(*reference, *det))
      out["classes"][fx::ToString(a.cls)] = {{"kappa", num(a.kappa)},
                                             {"reference_samples", a.reference_samples},
                                             {"reference_samples_agreeing", a.reference_samples_agreeing},
                                             {"reference_events", a.events.reference},
                                             {"detected_events", a.events.detected},
                                             {"matched", a.events.matched},
                                             {"f1", num(a.events.f1)},
                                             {"onset_rms_samples", num(a.events.onset_rms_samples)},
                                             {"offset_rms_samples", num(a.events.offset_rms_samples)}};
    if (args->json_out) {
      std::cout << out.dump(2) << "\n";
      return;
    }
    std::cout << "input    " << rec->info.source_file << " (" << reference->labels.size() << " samples)\n";
    for (auto& [name, v] : out["classes"].items()) {
      char line[256];
      std::snprintf(line, sizeof line,
                    "%-9s kappa %6.3f   events: %lld reference, %lld detected, %lld matched, F1 %.3f\n",
                    name.c_str(), v["kappa"].is_null() ? NAN : v["kappa"].get<double>(),
                    static_cast<long long>(v["reference_events"].get<std::int64_t>()),
                    static_cast<long long>(v["detected_events"].get<std::int64_t>()),
                    static_cast<long long>(v["matched"].get<std::int64_t>()),
                    v["f1"].is_null() ? NAN : v["f1"].get<double>());
      std::cout << line;
    }
  });
}

}  // namespace regard::app
