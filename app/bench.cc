// regard bench: every speed-against-accuracy trade-off measured on this machine in one run, as
// tables (CSV, JSON) and charts (gnuplot): which setting costs what, and how far from the reference.
#include <cstdio>

#include "commands.h"
#include "regard/tradeoffs/tradeoffs.h"

namespace regard::app {

void AddBenchCommand(CLI::App& app) {
  struct Args {
    std::string out = "out/bench";
    bool quick = false;
    std::vector<std::string> only;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("bench",
                                     "Measure every speed-against-accuracy trade-off on this machine: tables "
                                     "and charts (docs/performance.md)");
  cmd->add_option("--out", args->out, "the folder for bench.json, <trade-off>.csv, .svg and .png")
      ->capture_default_str();
  cmd->add_flag("--quick", args->quick, "smaller scenes and fewer settings (about a minute)");
  std::string names;
  for (const std::string& n : tradeoffs::Names()) names += (names.empty() ? "" : ", ") + n;
  cmd->add_option("--only", args->only, "only these trade-offs: " + names);
  cmd->callback([args] {
    tradeoffs::Options o;
    o.quick = args->quick;
    o.only = args->only;
    o.progress = [](const std::string& line) {
      std::printf("measured    %s\n", line.c_str());
      std::fflush(stdout);
    };
    const tradeoffs::Machine machine = tradeoffs::DescribeMachine();
    std::printf("machine     %s\n", machine.Describe().c_str());
    auto r = tradeoffs::RunTradeOffs(o);
    if (!r.ok()) return void(g_exit_code = Fail("bench", r.status()));
    int charts = 0;
    std::string why;
    if (Status w = tradeoffs::Write(*r, machine, args->quick, args->out, &charts, &why); !w.ok())
      return void(g_exit_code = Fail("bench", w));
    for (const tradeoffs::TradeOff& t : *r) {
      std::printf("\n%s (%s)\n  %s\n  error: %s\n", t.title.c_str(), t.name.c_str(), t.scene.c_str(),
                  t.error_label.c_str());
      std::printf("  %-22s %14s %10s %12s\n", "setting", ("s/" + t.cost_unit).c_str(), "relative", "error");
      for (const tradeoffs::Point& p : t.points)
        std::printf("  %-22s %14.3g %10.3f %12.4g %s%s\n", p.setting.c_str(), p.seconds, p.relative_cost,
                    p.error, p.is_default ? " default" : "", p.pareto ? " pareto" : "");
    }
    std::printf("\nwrote       %s/bench.json, <trade-off>.csv", args->out.c_str());
    if (why.empty())
      std::printf(", %d charts (.svg, .png)\n", charts);
    else
      std::printf("; no charts: %s\n", why.c_str());
  });
}

}  // namespace regard::app
