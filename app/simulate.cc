#include <iostream>

#include "commands.h"
#include "regard/ingest/synthetic.h"

namespace regard::app {

void AddSimulate(CLI::App& app) {
  struct Args {
    std::string out, format = "tobii-g3";
    ingest::SimulationOptions sim;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "Write a synthetic recording with planted truth in a vendor format");
  cmd->add_option("OUT", args->out,
                  "output file (e.g. gazedata.gz for tobii-g3, gaze_positions.csv for pupil-core)")
      ->required();
  cmd->add_option("--format", args->format, "tobii-g3 or pupil-core")
      ->check(CLI::IsMember({"tobii-g3", "pupil-core"}));
  cmd->add_option("--duration", args->sim.duration_s, "seconds")->capture_default_str();
  cmd->add_option("--rate", args->sim.rate_hz, "sampling rate, Hz")->capture_default_str();
  cmd->add_option("--noise", args->sim.noise_deg, "per-axis angular noise sigma per eye, degrees")
      ->capture_default_str();
  cmd->add_option("--seed", args->sim.seed, "random seed")->capture_default_str();
  cmd->callback([args] {
    if (std::string e = args->sim.Check(); !e.empty()) {
      std::cerr << "regard simulate: " << e << "\n";
      g_exit_code = 1;
      return;
    }
    ingest::Simulation sim = ingest::Simulate(args->sim);
    Status st = args->format == "tobii-g3" ? ingest::WriteTobiiG3(sim.recording, args->out)
                                           : ingest::WritePupilCoreCsv(sim.recording, args->out);
    if (!st.ok()) {
      std::cerr << "regard simulate: " << st.ToString() << "\n";
      g_exit_code = 1;
      return;
    }
    const double s = args->sim.noise_deg;
    std::cout << "wrote " << args->out << " (" << args->format << "): " << sim.recording.samples.size()
              << " samples, " << sim.fixations.size() << " planted fixations, " << sim.blink_samples
              << " blink samples\n"
              << "planted precision per eye: STD " << s * std::sqrt(2.0) << " deg, RMS-S2S " << 2 * s
              << " deg\n";
  });
}

}  // namespace regard::app
