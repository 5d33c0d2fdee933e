// Detector speed on a synthetic one-hour 1000 Hz binocular recording (3.6 M samples), one core.
//
//   build/bench/fixations_bench
// Reports samples/s of each stage: gaze angles (combining the eyes), I-VT, I-DT (both dispersion
// measures), I-VDT, the adaptive detector; and the
// memory of the samples, the angles and the labels.
#include <benchmark/benchmark.h>

#include "regard/fixations/detect.h"
#include "regard/ingest/synthetic.h"

namespace {

namespace fx = regard::fixations;

const regard::Recording& Hour() {
  static const regard::Recording rec = [] {
    regard::ingest::SimulationOptions o;
    o.duration_s = 3600;
    o.rate_hz = 1000;
    o.noise_deg = 0.05;
    return regard::ingest::Simulate(o).recording;
  }();
  return rec;
}

const fx::GazeAngles& HourAngles() {
  static const fx::GazeAngles a = *fx::ComputeGazeAngles(Hour());
  return a;
}

void Report(benchmark::State& state, std::size_t events) {
  const auto n = static_cast<std::int64_t>(Hour().samples.size());
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["samples_MB"] = static_cast<double>(Hour().samples.bytes()) / 1e6;
  const fx::GazeAngles& a = HourAngles();
  state.counters["angles_MB"] =
      static_cast<double>(a.size() * (sizeof(regard::Timestamp) + sizeof(regard::Vec3f) + 1)) / 1e6;
  state.counters["events"] = static_cast<double>(events);
}

void BM_GazeAngles(benchmark::State& state) {
  Hour();  // simulate outside the timed loop
  for (auto _ : state) {
    auto a = fx::ComputeGazeAngles(Hour());
    benchmark::DoNotOptimize(a->direction.data());
  }
  Report(state, 0);
}
BENCHMARK(BM_GazeAngles)->Unit(benchmark::kMillisecond);

void BM_Ivt(benchmark::State& state) {
  HourAngles();
  std::size_t events = 0;
  for (auto _ : state) events = fx::DetectIvt(HourAngles(), Hour(), fx::IvtOptions{}).events.size();
  Report(state, events);
}
BENCHMARK(BM_Ivt)->Unit(benchmark::kMillisecond);

// The stages every detector shares: blinks from the losses, and the events from the labels (here
// I-VT's): the direction, dispersion and per-eye averages of each.
void BM_Blinks(benchmark::State& state) {
  HourAngles();
  std::vector<fx::SampleClass> labels;
  for (auto _ : state) {
    fx::LabelBlinks(HourAngles(), fx::BlinkOptions{}, &labels);
    benchmark::DoNotOptimize(labels.data());
  }
  Report(state, 0);
}
BENCHMARK(BM_Blinks)->Unit(benchmark::kMillisecond);

void BM_Events(benchmark::State& state) {
  const fx::Detection d = fx::DetectIvt(HourAngles(), Hour(), fx::IvtOptions{});
  // The longest step an I-VT event spans: its gap fill-in, plus one sample period.
  const regard::Duration max_step =
      static_cast<regard::Duration>(fx::IvtOptions{}.max_gap_ms * 1e6) + HourAngles().sample_period;
  std::size_t events = 0;
  for (auto _ : state) events = fx::BuildEvents(HourAngles(), Hour(), d.labels, {}, max_step).size();
  Report(state, events);
}
BENCHMARK(BM_Events)->Unit(benchmark::kMillisecond);

void BM_Idt(benchmark::State& state) {
  HourAngles();
  std::size_t events = 0;
  for (auto _ : state) events = fx::DetectIdt(HourAngles(), Hour(), fx::IdtOptions{}).events.size();
  Report(state, events);
}
BENCHMARK(BM_Idt)->Unit(benchmark::kMillisecond);

// The maximum pairwise angle (Pupil's measure): exact, with the hull built only where the bounds
// leave the decision open — its cost over the sum of ranges is the ratio to BM_Idt.
void BM_IdtMaxAngle(benchmark::State& state) {
  HourAngles();
  fx::IdtOptions o;
  o.dispersion = fx::Dispersion::kMaxAngle;
  std::size_t events = 0;
  for (auto _ : state) events = fx::DetectIdt(HourAngles(), Hour(), o).events.size();
  Report(state, events);
}
BENCHMARK(BM_IdtMaxAngle)->Unit(benchmark::kMillisecond);

void BM_Ivdt(benchmark::State& state) {
  HourAngles();
  std::size_t events = 0;
  for (auto _ : state) events = fx::DetectIvdt(HourAngles(), Hour(), fx::IvdtOptions{}).events.size();
  Report(state, events);
}
BENCHMARK(BM_Ivdt)->Unit(benchmark::kMillisecond);

// The adaptive detector: REMoDNaV's defaults (with the median-filtered first pass), and the
// presets for static and moving stimuli.
void BM_Adaptive(benchmark::State& state, const char* preset) {
  HourAngles();
  const fx::AdaptiveOptions o = fx::FindPreset(preset)->config.adaptive;
  std::size_t events = 0;
  for (auto _ : state) events = fx::DetectAdaptive(HourAngles(), Hour(), o).events.size();
  Report(state, events);
}
BENCHMARK_CAPTURE(BM_Adaptive, remodnav, "remodnav")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Adaptive, static, "adaptive-static")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Adaptive, moving, "adaptive-moving")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
