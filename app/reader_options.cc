#include "reader_options.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

namespace regard::app {

ingest::IngestOptions ReaderArgs::Build() const {
  ingest::IngestOptions o = options;
  o.mapping_file = mapping;
  if (!screen.empty())
    o.screen = ScreenGeometry{screen[0], screen[1], static_cast<int>(screen[2]), static_cast<int>(screen[3]),
                              screen[4]};
  o.progress = ReadingProgress(file);
  return o;
}

std::function<void(std::int64_t, std::int64_t)> ReadingProgress(const std::string& file) {
  // Quiet for the first two seconds (most files are read by then), then a line a second on a
  // terminal (rewritten in place) or one every ten seconds in a log.
  struct State {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(), last = start;
    bool printed = false;
  };
  auto state = std::make_shared<State>();
  const bool tty = ::isatty(2) != 0;
  return [state, tty, file](std::int64_t bytes, std::int64_t expected) {
    const auto now = std::chrono::steady_clock::now();
    if (now - state->start < std::chrono::seconds(2) || now - state->last < std::chrono::seconds(tty ? 1 : 10))
      return;
    state->last = now;
    const double mb = static_cast<double>(bytes) / 1e6, of = static_cast<double>(expected) / 1e6;
    const double pct = expected > 0 ? std::min(99.0, 100.0 * static_cast<double>(bytes) / static_cast<double>(expected)) : 0;
    std::fprintf(stderr, "%sreading %s: %.0f MB of about %.0f MB (%.0f %%), %.0f s%s", tty ? "\r" : "", file.c_str(),
                 mb, std::max(of, mb), pct, std::chrono::duration<double>(now - state->start).count(), tty ? "" : "\n");
    if (tty) std::fflush(stderr);
    state->printed = true;
  };
}

namespace {
template <class E>
void AddPolicy(CLI::App* cmd, const std::string& name, E* value, const std::map<std::string, E>& choices,
               const std::string& help) {
  std::vector<std::string> names;
  for (const auto& [k, v] : choices) names.push_back(k);
  // CLI11 puts each transform() first: the name check added last runs first, so a typo reads
  // "bogus not in {error,skip}" before the mapping to the enum.
  cmd->add_option(name, *value, help)
      ->transform(CLI::CheckedTransformer(choices, CLI::ignore_case).description(""))
      ->transform(CLI::IsMember(names, CLI::ignore_case))
      ->type_name("POLICY");
}
}  // namespace

void AddReaderOptions(CLI::App* cmd, ReaderArgs* args) {
  cmd->add_option("FILE", args->file, "the recording (plain or .gz), or a vendor's export folder")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--format", args->options.format,
                  "reader to use instead of detecting it (see `regard formats`)");
  cmd->add_option("--mapping,--format-file", args->mapping,
                  "YAML column mapping for the delimited reader (docs/formats.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--screen", args->screen,
                  "screen geometry for pixels -> degrees: WIDTH_M HEIGHT_M WIDTH_PX HEIGHT_PX DISTANCE_M")
      ->expected(5);
  cmd->add_option("--min-confidence", args->options.min_confidence, "Pupil confidence threshold")
      ->capture_default_str();
  using ingest::AnomalyPolicy;
  using ingest::MalformedRowPolicy;
  AddPolicy(cmd, "--on-malformed", &args->options.on_malformed,
            std::map<std::string, MalformedRowPolicy>{{"error", MalformedRowPolicy::kError},
                                                      {"skip", MalformedRowPolicy::kSkip}},
            "malformed rows: error (default) or skip and report");
  const std::map<std::string, AnomalyPolicy> policies{
      {"warn", AnomalyPolicy::kWarn}, {"error", AnomalyPolicy::kError}, {"repair", AnomalyPolicy::kRepair}};
  AddPolicy(cmd, "--non-monotonic", &args->options.timestamps.non_monotonic, policies,
            "backward timestamps: warn (default), error, or repair (sort by time)");
  AddPolicy(cmd, "--duplicates", &args->options.timestamps.duplicates, policies,
            "duplicate timestamps: warn (default), error, or repair (keep the first)");
  AddPolicy(
      cmd, "--clock-jumps", &args->options.timestamps.clock_jumps,
      std::map<std::string, AnomalyPolicy>{{"warn", AnomalyPolicy::kWarn}, {"error", AnomalyPolicy::kError}},
      "clock jumps: warn (default) or error");
}

}  // namespace regard::app
