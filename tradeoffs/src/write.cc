// The trade-offs' figures as files: bench.json, a CSV per trade-off, and charts drawn by gnuplot
// (a script per chart, run as a child process; SVG and PNG).
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "regard/core/files.h"
#include "regard/tradeoffs/tradeoffs.h"

namespace regard::tradeoffs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Num(double v) {
  if (!std::isfinite(v)) return "NA";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// A gnuplot string literal.
std::string Quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '\n') {
      q += "\\n";  // gnuplot breaks the line here
      continue;
    }
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

// Time per event against the scene's size, log–log, one point per setting.
std::string GrowthScript(const TradeOff& t, const Machine& m, const std::string& terminal,
                         const fs::path& out) {
  std::string s;
  s += "set terminal " + terminal + "\nset output " + Quote(out.string()) + "\n";
  s += "set encoding utf8\nset title " + Quote(t.title + "\n" + m.Describe()) + " noenhanced\n";
  s += "set xlabel " + Quote(t.x_label) + " noenhanced\nset ylabel " +
       Quote("time per " + t.cost_unit + " (µs), this run") + " noenhanced\n";
  s += "set logscale xy\nset grid\nset key off\nset format y \"%g\"\n";
  s += "set offsets graph 0.05, graph 0.2, graph 0.15, graph 0.1\n$points << EOD\n";
  for (const Point& p : t.points) {
    const auto x = p.extra.find(t.x_key);
    if (x == p.extra.end()) continue;
    s += Num(x->second) + " " + Num(1e6 * p.seconds) + " " + Quote(p.setting) + "\n";
  }
  s += "EOD\nplot $points using 1:2 with linespoints pt 7 ps 1.3 lw 2 lc rgb '#1b9e77', "
       "$points using 1:2:3 with labels offset 0.8,0.9 left noenhanced\n";
  return s;
}

std::string Script(const TradeOff& t, const Machine& m, const std::string& terminal, const fs::path& out) {
  if (!t.x_key.empty()) return GrowthScript(t, m, terminal, out);
  std::string s;
  s += "set terminal " + terminal + "\nset output " + Quote(out.string()) + "\n";
  s += "set encoding utf8\nset title " + Quote(t.title + "\n" + m.Describe()) + " noenhanced\n";
  const auto d = std::find_if(t.points.begin(), t.points.end(), [](const Point& p) { return p.is_default; });
  const std::string base = d != t.points.end() ? d->setting : t.points.front().setting;
  s += "set xlabel " +
       Quote("time per " + t.cost_unit + ", relative to " + base + " (measured in the same run)") +
       " noenhanced\n";
  s += "set ylabel " + Quote(t.error_label) + " noenhanced\n";
  s += "set logscale x\nset grid\nset key top right\nset offsets graph 0.08, graph 0.15, graph 0.1, graph "
       "0.1\n";
  if (t.log_error) s += "set logscale y\nset format y \"%g\"\n";
  // Data blocks: every point, the front (by cost), the default.
  s += "$points << EOD\n";
  for (const Point& p : t.points)
    s += Num(p.relative_cost) + " " + Num(p.error) + " " + Quote(p.setting) + "\n";
  s += "EOD\n$front << EOD\n";
  std::vector<const Point*> front;
  for (const Point& p : t.points)
    if (p.pareto) front.push_back(&p);
  std::sort(front.begin(), front.end(),
            [](const Point* a, const Point* b) { return a->relative_cost < b->relative_cost; });
  for (const Point* p : front) s += Num(p->relative_cost) + " " + Num(p->error) + "\n";
  s += "EOD\n$default << EOD\n";
  if (d != t.points.end()) s += Num(d->relative_cost) + " " + Num(d->error) + "\n";
  s += "EOD\n";
  s += "plot $front using 1:2 with lines lw 2 lc rgb '#d95f02' title 'Pareto front', "
       "$points using 1:2 with points pt 7 ps 1.3 lc rgb '#1b9e77' title 'settings', "
       "$default using 1:2 with points pt 6 ps 2.6 lw 2 lc rgb '#333333' title 'default', "
       "$points using 1:2:3 with labels offset 0.8,0.9 left noenhanced notitle\n";
  return s;
}

// Runs gnuplot on the script; "" or why not.
std::string Gnuplot(const std::string& script, const fs::path& script_file) {
  if (Status w = WriteFileAtomically(script_file, script); !w.ok()) return w.message();
  const std::string cmd = "gnuplot " + Quote(script_file.string()) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return "cannot start gnuplot";
  std::string output;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) output += buf;
  const int rc = pclose(p);
  if (rc == -1 || !WIFEXITED(rc)) return "gnuplot did not finish";
  if (WEXITSTATUS(rc) == 127) return "gnuplot is not installed (apt install gnuplot-nox)";
  if (WEXITSTATUS(rc) != 0) return "gnuplot failed: " + output;
  return "";
}

}  // namespace

Status Write(const std::vector<TradeOff>& tradeoffs, const Machine& machine, bool quick, const fs::path& dir,
             int* charts, std::string* why_no_charts) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return IoError(dir.string() + ": cannot create the folder: " + ec.message());
  json all = {{"machine",
               {{"cpu", machine.cpu},
                {"cores", machine.cores},
                {"memory_gb", machine.memory_gb},
                {"os", machine.os},
                {"gl_renderer", machine.gl_renderer},
                {"description", machine.Describe()}}},
              {"quick", quick},
              {"tradeoffs", json::array()}};
  if (charts) *charts = 0;
  std::string no_charts;
  for (const TradeOff& t : tradeoffs) {
    json jt = {{"name", t.name},           {"title", t.title},
               {"cost_unit", t.cost_unit}, {"error_label", t.error_label},
               {"reference", t.reference}, {"scene", t.scene},
               {"note", t.note},           {"points", json::array()}};
    std::vector<std::string> extras;
    for (const Point& p : t.points)
      for (const auto& [k, v] : p.extra)
        if (std::find(extras.begin(), extras.end(), k) == extras.end()) extras.push_back(k);
    std::string unit = t.cost_unit;
    std::replace(unit.begin(), unit.end(), ' ', '_');
    std::string csv = "setting,seconds_per_" + unit + ",relative_cost,error,default,pareto";
    for (const std::string& k : extras) {
      csv += ',';
      csv += k;
    }
    csv += "\n";
    for (const Point& p : t.points) {
      json jp = {{"setting", p.setting}, {"seconds", p.seconds},    {"relative_cost", p.relative_cost},
                 {"error", p.error},     {"default", p.is_default}, {"pareto", p.pareto}};
      for (const std::string& f :
           {CsvField(p.setting), Num(p.seconds), Num(p.relative_cost), Num(p.error),
            std::string(p.is_default ? "1" : "0"), std::string(p.pareto ? "1" : "0")}) {
        csv += f;
        csv += ',';
      }
      csv.pop_back();
      for (const std::string& k : extras) {
        const auto it = p.extra.find(k);
        csv += ',';
        csv += it == p.extra.end() ? std::string("NA") : Num(it->second);
        if (it != p.extra.end()) jp[k] = it->second;
      }
      csv += "\n";
      jt["points"].push_back(jp);
    }
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(dir / (t.name + ".csv"), csv));
    all["tradeoffs"].push_back(jt);
    if (!no_charts.empty() || t.points.empty()) continue;
    for (const auto& [terminal, ext] :
         {std::pair<std::string, std::string>{"svg size 800,520 font 'sans,11'", ".svg"},
          {"pngcairo size 1000,650 font 'sans,10'", ".png"}}) {
      no_charts = Gnuplot(Script(t, machine, terminal, dir / (t.name + ext)), dir / (t.name + ext + ".gp"));
      fs::remove(dir / (t.name + ext + ".gp"), ec);
      if (!no_charts.empty()) break;
    }
    if (no_charts.empty() && charts) ++*charts;
  }
  if (why_no_charts) *why_no_charts = no_charts;
  return WriteFileAtomically(dir / "bench.json", all.dump(2));
}

}  // namespace regard::tradeoffs
