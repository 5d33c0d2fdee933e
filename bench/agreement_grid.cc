// Agreement of many detector settings with per-sample human labels, each file read once: what
// `regard agreement --labels` prints, for a grid of settings (bench/andersson2017/evaluate.py).
//
// Usage: agreement_grid MAPPING LABEL_COLUMN FILE... < SETTINGS
//   SETTINGS: one setting per line, as regard's options: --preset P, --method M, --set KEY=VALUE.
// Prints one JSON object per line: {"setting": line index, "file": path, "classes": {class: {"kappa",
// "f1"}}} for each class the labels hold (Andersson et al. 2017 coding).
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"
#include "regard/ingest/ingest.h"

namespace fx = regard::fixations;

namespace {

regard::Result<fx::DetectorConfig> Parse(const std::string& line) {
  std::istringstream in(line);
  std::string word, method, preset;
  std::vector<std::string> sets;
  while (in >> word) {
    std::string value;
    if (!(in >> value)) return regard::InvalidArgument("'" + line + "': " + word + " needs a value");
    if (word == "--method") {
      method = value;
    } else if (word == "--preset") {
      preset = value;
    } else if (word == "--set") {
      sets.push_back(value);
    } else {
      return regard::InvalidArgument("'" + line + "': expected --method, --preset or --set, got " + word);
    }
  }
  return fx::MakeDetectorConfig(method, preset, sets);
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: agreement_grid MAPPING LABEL_COLUMN FILE... < SETTINGS\n";
    return 2;
  }
  std::vector<fx::DetectorConfig> settings;
  for (std::string line; std::getline(std::cin, line);) {
    if (line.empty()) continue;
    auto c = Parse(line);
    if (!c.ok()) {
      std::cerr << "agreement_grid: " << c.status().message() << "\n";
      return 1;
    }
    settings.push_back(*c);
  }
  regard::ingest::IngestOptions io;
  io.mapping_file = argv[1];
  const std::string column = argv[2];
  const fx::SampleClass classes[] = {fx::SampleClass::kFixation, fx::SampleClass::kSaccade,
                                     fx::SampleClass::kPso, fx::SampleClass::kPursuit,
                                     fx::SampleClass::kBlink};
  for (int f = 3; f < argc; ++f) {
    auto rec = regard::ingest::ReadRecording(argv[f], io);
    if (!rec.ok()) {
      std::cerr << "agreement_grid: " << rec.status().message() << "\n";
      return 1;
    }
    const regard::SampleLabels* labels = nullptr;
    for (const regard::SampleLabels& l : rec->labels)
      if (l.name == column) labels = &l;
    if (!labels) {
      std::cerr << "agreement_grid: " << argv[f] << ": no label column '" << column << "'\n";
      return 1;
    }
    const std::vector<fx::SampleClass> ref = fx::ClassesFromLabels(*labels, fx::AnderssonClasses());
    for (std::size_t s = 0; s < settings.size(); ++s) {
      auto d = fx::Detect(*rec, settings[s]);
      if (!d.ok()) {
        std::cerr << "agreement_grid: " << argv[f] << ": " << d.status().message() << "\n";
        return 1;
      }
      nlohmann::json out = {{"setting", s}, {"file", argv[f]}, {"classes", nlohmann::json::object()}};
      for (fx::SampleClass c : classes) {
        if (std::find(ref.begin(), ref.end(), c) == ref.end()) continue;
        const fx::EventMatch m =
            fx::MatchEvents(fx::RunsOf(ref, c), fx::EventIntervals(d->events, fx::KindOf(c)));
        out["classes"][fx::ToString(c)] = {{"kappa", Number(fx::CohensKappa(ref, d->labels, c))},
                                           {"f1", Number(m.f1)}};
      }
      std::cout << out.dump() << "\n";
    }
  }
  return 0;
}
