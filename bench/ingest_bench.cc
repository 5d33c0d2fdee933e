// Reader throughput (MB/s, samples/s) on real files repeated in memory to a few hundred MB, and
// pandas.read_csv on the same CSV as the baseline, measured in the same run.
//
//   ./dev bench                       (or build/bench/ingest_bench --benchmark_filter=Pupil)
// Needs ../shared/data (or REGARD_DATA_DIR); pandas from Debian's python3-pandas.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "regard/ingest/ingest.h"

namespace fs = std::filesystem;
using regard::ingest::IngestOptions;
using regard::ingest::ReadRecordingFromMemory;

namespace {

fs::path DataDir() {
  if (const char* e = std::getenv("REGARD_DATA_DIR")) return e;
  return fs::path(REGARD_SOURCE_DIR) / ".." / "shared" / "data";
}

std::string ReadAll(const fs::path& p) {
  gzFile f = gzopen(p.c_str(), "rb");
  if (!f) return {};
  std::string out;
  char buf[1 << 16];
  int n;
  while ((n = gzread(f, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  gzclose(f);
  return out;
}

// The file's content with its body (everything after the first `header_lines` lines) repeated
// until the total reaches `target` bytes.
std::string Repeated(const std::string& text, int header_lines, std::size_t target) {
  std::size_t cut = 0;
  for (int i = 0; i < header_lines; ++i) cut = text.find('\n', cut) + 1;
  std::string head = text.substr(0, cut), body = text.substr(cut);
  std::string out = head;
  out.reserve(target + body.size());
  while (out.size() < target) out += body;
  return out;
}

constexpr std::size_t kTarget = 256u << 20;

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void RunReader(benchmark::State& state, const std::string& data, const std::string& name,
               const IngestOptions& o, double* seconds_per_read = nullptr) {
  std::size_t samples = 0, sample_bytes = 0;
  double total = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    auto rec = ReadRecordingFromMemory(data, name, o);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!rec.ok()) {
      state.SkipWithError(rec.status().ToString().c_str());
      return;
    }
    samples = rec->samples.size();
    benchmark::DoNotOptimize(rec->samples.time().data());
    sample_bytes = rec->samples.bytes();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * samples));
  state.counters["input_MB"] = static_cast<double>(data.size()) / 1e6;
  state.counters["samples_MB"] = static_cast<double>(sample_bytes) / 1e6;
  state.counters["peak_rss_MB"] = PeakRssMb();
  if (seconds_per_read) *seconds_per_read = total / static_cast<double>(state.iterations());
}

void BM_PupilCoreCsv(benchmark::State& state) {
  const fs::path src = DataDir() / "pupil-core-tutorials/tutorial05/gaze_positions.csv";
  std::string text = ReadAll(src);
  if (text.empty()) return state.SkipWithError(("missing " + src.string()).c_str());
  const std::string data = Repeated(text, 1, kTarget);
  IngestOptions o;
  o.format = "pupil-core";
  double ours = 0;
  RunReader(state, data, "gaze_positions.csv", o, &ours);
  // Baseline: pandas.read_csv on the same bytes, from a file in the page cache.
  const fs::path tmp =
      fs::temp_directory_path() / ("regard_bench_pupil_" + std::to_string(getpid()) + ".csv");
  std::ofstream(tmp, std::ios::binary).write(data.data(), static_cast<std::streamsize>(data.size()));
  const std::string cmd =
      "/usr/bin/python3 " + std::string(REGARD_SOURCE_DIR) + "/bench/pandas_baseline.py " + tmp.string();
  double pandas = 0;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    if (std::fscanf(p, "%lf", &pandas) != 1) pandas = 0;
    pclose(p);
  }
  fs::remove(tmp);
  if (pandas > 0) {
    state.counters["pandas_MB_per_s"] = static_cast<double>(data.size()) / 1e6 / pandas;
    state.counters["speedup_vs_pandas"] = pandas / ours;
  }
}
BENCHMARK(BM_PupilCoreCsv)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_TobiiG3Ndjson(benchmark::State& state) {
  const fs::path src = DataDir() / "eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz";
  std::string text = ReadAll(src);
  if (text.empty()) return state.SkipWithError(("missing " + src.string()).c_str());
  IngestOptions o;
  o.format = "tobii-g3";
  RunReader(state, Repeated(text, 0, kTarget), "gazedata", o);
}
BENCHMARK(BM_TobiiG3Ndjson)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_EyeLinkAsc(benchmark::State& state) {
  const fs::path src = DataDir() / "eyelink/data1.asc.gz";
  std::string text = ReadAll(src);
  if (text.empty()) return state.SkipWithError(("missing " + src.string()).c_str());
  IngestOptions o;
  o.format = "eyelink-asc";
  RunReader(state, Repeated(text, 0, kTarget), "data1.asc", o);
}
BENCHMARK(BM_EyeLinkAsc)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_SranipalCsv(benchmark::State& state) {
  const fs::path src = DataDir() / "eyedentify3d/HTC_Vive_Pro/TESTNA01_360VR_Fist3.csv";
  std::string text = ReadAll(src);
  if (text.empty()) return state.SkipWithError(("missing " + src.string()).c_str());
  IngestOptions o;
  o.format = "sranipal";
  RunReader(state, Repeated(text, 1, kTarget), "vive.csv", o);
}
BENCHMARK(BM_SranipalCsv)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
