#include "reader_options.h"

#include <algorithm>

namespace regard::app {

ingest::IngestOptions ReaderArgs::Build() const {
  ingest::IngestOptions o = options;
  o.mapping_file = mapping;
  if (!screen.empty())
    o.screen = ScreenGeometry{screen[0], screen[1], static_cast<int>(screen[2]), static_cast<int>(screen[3]),
                              screen[4]};
  return o;
}

Result<Recording> ReaderArgs::Read(const std::string& path, ProgressLine* progress) const {
  ingest::IngestOptions o = Build();
  if (progress) {
    progress->Step("reading " + path, 0, ProgressLine::Unit::kBytes);
    o.progress = [progress](std::int64_t bytes, std::int64_t expected) {
      progress->Set(static_cast<std::uint64_t>(std::max<std::int64_t>(0, bytes)),
                    static_cast<std::uint64_t>(std::max<std::int64_t>(0, expected)));
    };
  }
  Result<Recording> rec = ingest::ReadRecording(path, o);
  if (progress) progress->End();
  return rec;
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
