// Speed against accuracy: each knob that trades one for the other, measured setting by setting on
// the same machine in one run, against a reference measured in that run, and drawn as a chart
// (accuracy on one axis, cost on the other, the Pareto front marked) — what `regard bench` does.
//
// Costs are times per event (or per sample), also given as a ratio to the default setting's
// time measured in the same run, which is what the charts plot: a figure from another machine or
// another run is never compared. Errors are against a reference setting (named per trade-off).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "regard/core/status.h"

namespace regard::tradeoffs {

struct Point {
  std::string setting;       // "512²", "shadowmap 64²", "k = 3"
  double seconds = 0;        // the cost: seconds per event (or per sample; see TradeOff::cost_unit)
  double relative_cost = 0;  // seconds / the default setting's seconds, from the same run
  double error = 0;          // against the reference, in TradeOff::error_label's terms
  std::map<std::string, double> extra;  // further figures (memory_mb, rays_per_event, ...)
  bool is_default = false;
  bool pareto = false;  // no other point is as cheap and as accurate, and better in one
};

struct TradeOff {
  std::string name;         // "resolution": file names and --only
  std::string title;        // the chart's title
  std::string cost_unit;    // "event" or "sample"
  std::string error_label;  // the y axis: "relative L1 against 2048²"
  std::string reference;    // what the errors are measured against
  std::string scene;        // what was measured on (scene, events)
  std::string note;         // what the chart shows, which setting is the default and why
  bool log_error = true;    // the y axis on a log scale (every error > 0)
  // A growth chart instead of a trade-off (no error, no front): the time per event against
  // Point::extra[x_key] (both axes logarithmic), relative costs against the first point.
  std::string x_key, x_label;
  std::vector<Point> points;
};

// The machine the figures come from: CPU model, cores, memory, the OS, the OpenGL renderer.
struct Machine {
  std::string cpu, os, gl_renderer;
  int cores = 0;
  double memory_gb = 0;
  std::string Describe() const;  // one line
};
Machine DescribeMachine();

// $REGARD_DATA_DIR, else the source tree's ../shared/data.
std::filesystem::path DefaultDataDir();
std::filesystem::path DefaultMappingFile();  // the source tree's bench/data/andersson2017.format.yaml

struct Options {
  bool quick = false;             // smaller scenes and fewer settings (a CI check, ~1 min)
  std::vector<std::string> only;  // trade-off names; empty: all
  // The shared data (the detectors' trade-off reads andersson2017/ there) and the benchmark's
  // column mapping (bench/data/andersson2017.format.yaml).
  std::filesystem::path data_dir = DefaultDataDir();
  std::filesystem::path mapping_file = DefaultMappingFile();
  std::function<void(const std::string&)> progress;  // a line per setting measured
};

// The trade-offs this build can measure, in order: resolution, visibility, cutoff, baker, detectors,
// por, dwell, triangles, targets (how the cost grows with the scene), savings and savings-large
// (what the automatic resolution, tiles and culling save against 1024² everywhere, on 200 and 2,000
// targets).
std::vector<std::string> Names();

// Runs them. Errors: an unknown name in `only` (listing the known ones), a scene that cannot be
// made (a temporary folder that cannot be written). Without the benchmark's data the detectors'
// trade-off is left out when all are asked for (and is an error when asked for by name).
Result<std::vector<TradeOff>> RunTradeOffs(const Options& options);

// Sets Point::pareto on every point that no other point dominates (cost ≤, error ≤, one <).
void MarkPareto(TradeOff* t);

// <dir>/bench.json (the machine, every trade-off and point), <dir>/<name>.csv and, where gnuplot
// runs, <dir>/<name>.svg and .png. `charts` (if given) is set to how many charts were drawn;
// without gnuplot the tables are still written and `*why_no_charts` says why.
Status Write(const std::vector<TradeOff>& tradeoffs, const Machine& machine, bool quick,
             const std::filesystem::path& dir, int* charts = nullptr, std::string* why_no_charts = nullptr);

}  // namespace regard::tradeoffs
