// Fixation detectors: I-VT after Olsen (2012, the Tobii I-VT filter), I-DT after Salvucci &
// Goldberg (2000), I-VDT after Komogortsev & Karpov (2013), an adaptive detector after Nyström &
// Holmqvist (2010) and REMoDNaV (Dar, Wagner & Hanke 2021), and dwell mode (Pfeiffer & Memili
// 2016, section 6.5). Each labels every sample and turns runs of labels into ViewingEvents.
//
//   auto angles = ComputeGazeAngles(recording);                 // frame and eyes chosen there
//   Detection d = DetectIvt(*angles, recording, IvtOptions{});  // or Preset("tobii-ivt")
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/recording.h"
#include "regard/core/viewing_event.h"
#include "regard/fixations/angles.h"

namespace regard::fixations {

// What a detector says of one sample.
// kPso: a post-saccadic oscillation (glissade), which coders call neither fixation nor saccade.
enum class SampleClass : std::uint8_t { kUnclassified = 0, kFixation, kSaccade, kPursuit, kBlink, kPso };
inline constexpr int kNumSampleClasses = 6;
const char* ToString(SampleClass c);
// The event type of a run of samples of class c (kUnclassified -> kFixation: callers skip those),
// and back.
EventKind KindOf(SampleClass c);
SampleClass ClassOf(EventKind k);

// Blinks and loss, shared by every detector.
struct BlinkOptions {
  // A run of invalid samples is a blink if any of its samples is a vendor blink or a closed eye,
  // or if it lasts between these bounds (ms) — a typical blink takes 100-400 ms. Defaults 75, 500.
  double loss_blink_min_ms = 75.0;
  double loss_blink_max_ms = 500.0;
  // Samples this close (ms) before and after a blink are dropped too (lid movement distorts the
  // pupil). Default 0.
  double margin_ms = 0.0;
  std::string Check() const;
};

struct IvtOptions {
  // Gap fill-in: runs of invalid samples up to max_gap_ms are interpolated — never across a blink.
  bool gap_fill = true;
  double max_gap_ms = 75.0;
  // Noise reduction: moving median over this many samples (odd; Tobii: 3).
  bool noise_reduction = true;
  int median_samples = 3;
  // Velocity: angle between the first and last valid sample within a window of this length
  // centred on each sample, over their time difference (Tobii: 20 ms). At rates where the window
  // holds no neighbour, the adjacent samples are used.
  double velocity_window_ms = 20.0;
  // Samples slower than this are fixation samples (deg/s; Tobii I-VT: 30, Tobii glasses: 100).
  double threshold_deg_s = 30.0;
  // Merge adjacent fixations at most this far apart in time and angle (Tobii: 75 ms, 0.5°).
  bool merge = true;
  double merge_max_gap_ms = 75.0;
  double merge_max_angle_deg = 0.5;
  // Discard fixations shorter than this (ms; Tobii: 60) — their samples become unclassified.
  bool discard_short = true;
  double min_fixation_ms = 60.0;
  BlinkOptions blinks;
  std::string Check() const;  // "" or "field: rule"
};

enum class Dispersion {
  kRanges,    // Salvucci & Goldberg: (max x - min x) + (max y - min y), x/y angles in degrees
  kMaxAngle,  // the largest angle between any two of the window's 3D directions (Pupil Player)
};
// "ranges" / "max-angle", and back; ParseDispersion returns false for anything else.
const char* DispersionName(Dispersion d);
bool ParseDispersion(const std::string& name, Dispersion* d);

struct IdtOptions {
  double max_dispersion_deg = 1.0;  // threshold on the dispersion measure
  double min_duration_ms = 100.0;   // a window must last this long to be a fixation
  double max_duration_ms = 0.0;     // a fixation ends at this duration (0: no limit; Pupil: 220)
  // Invalid samples inside a window are skipped if their run is at most this long (never a blink).
  double max_gap_ms = 75.0;
  Dispersion dispersion = Dispersion::kRanges;
  BlinkOptions blinks;
  std::string Check() const;
};

// I-VDT after Komogortsev & Karpov (2013): saccades by velocity, then, between saccades, fixations
// by dispersion (I-DT) and the rest as smooth pursuit — pursuit looks like fixation to a velocity
// threshold alone.
struct IvdtOptions {
  double saccade_threshold_deg_s = 70.0;  // K&K 2013: 70°/s
  double min_pursuit_ms = 40.0;           // shorter intersaccadic leftovers stay unclassified
  IvtOptions ivt;  // gap fill, noise reduction, velocity window and blinks (threshold unused)
  IdtOptions idt = [] {
    IdtOptions o;
    o.max_dispersion_deg = 1.35;  // K&K 2013: 1.35°, 110 ms
    o.min_duration_ms = 110.0;
    return o;
  }();
  std::string Check() const;
};

// Adaptive detection in the manner of REMoDNaV (Dar, Wagner & Hanke 2021), built on Nyström &
// Holmqvist (2010): no fixed velocity threshold, but one taken from each recording's own velocity
// noise, so the same settings hold on a quiet and a noisy tracker. Steps:
//   1. spike filter (Stampe 1993) and Savitzky-Golay smoothing (quadratic, `smoothing_ms`) of the
//      gaze; velocities between consecutive samples (their own time steps: irregular sampling is fine);
//   2. the saccade peak threshold iterated from the velocities below it (centre + 2·f·spread until it
//      moves less than 1°/s), first over the whole recording on median-filtered velocities to find
//      the clear saccades, then within `context_ms` around each one; the saccade runs from the
//      velocity minimum below the onset threshold (centre + f·spread) before its peak to the one after;
//   3. a post-saccadic oscillation: velocity back above a threshold within `max_pso_ms` of the
//      saccade's end, smaller in amplitude than the saccade;
//   4. between saccades, more saccades with thresholds of that stretch alone (noise that changes
//      over a recording), until none is found;
//   5. what remains: fixation, or smooth pursuit where the gaze's slow speed (a line fitted over
//      `pursuit_window_ms`) passes `pursuit_threshold_deg_s`; a pursuit's borders lie where that speed
//      passes a share (`pursuit_border`) of the pursuit's median speed.
// Durations are in ms and checked against the samples' own times.
struct AdaptiveOptions {
  // Gap fill-in, as in I-VT: runs of invalid samples up to max_gap_ms are interpolated.
  bool gap_fill = true;
  double max_gap_ms = 75.0;
  bool spike_filter = true;    // Stampe (1993): a lone sample reversing direction takes a neighbour's value
  double smoothing_ms = 19.0;  // Savitzky-Golay window (quadratic); 0 or under 5 samples: none
  double median_ms = 50.0;     // median filter of the velocities that find the first saccades; 0: none
  double max_velocity_deg_s = 1000.0;  // faster steps are artefacts: the previous velocity is kept
  // Thresholds (deg/s): start above any saccade's peak; f = noise_factor.
  double start_threshold_deg_s = 300.0;
  double noise_factor = 5.0;
  // Centre and spread of the velocities below the threshold: median and MAD (scaled to σ, 1.4826 ×)
  // — REMoDNaV; false: mean and standard deviation — Nyström & Holmqvist (2010), with f = 3.
  bool robust = true;
  double context_ms = 1000.0;        // window of the per-saccade thresholds; 0: the whole recording's
  double max_saccade_rate_hz = 2.0;  // the first pass stops at this many saccades per second of data
  double min_saccade_ms = 10.0;
  double min_intersaccade_ms = 40.0;  // saccades at least this far apart
  double max_pso_ms = 40.0;           // 0: no PSO class
  double min_fixation_ms = 40.0;      // shorter intersaccadic stretches stay unclassified
  // Smooth pursuit: 0 turns it off (every intersaccadic stretch is a fixation, for static stimuli).
  double pursuit_threshold_deg_s = 2.0;
  double min_pursuit_ms = 40.0;
  // The slow speed is the slope of a straight line fitted to the gaze over this window around each
  // sample (REMoDNaV low-pass filters at 4 Hz instead; a line's slope stays unbiased at the ends).
  double pursuit_window_ms = 200.0;
  // A pursuit's borders: where its slow speed passes this share of its median speed (0.5: where a
  // step in speed is, after the fit's smoothing), or the threshold where that is higher.
  double pursuit_border = 0.5;
  // Where > 0, the pursuit threshold rises to this share of the recording's typical pursuit speed
  // (the median slow speed above pursuit_threshold_deg_s), if that is higher: slow-pursuit recordings
  // keep a low threshold, fast-pursuit ones do not call a fixation's drift pursuit. 0: off.
  double pursuit_relative = 0.0;
  BlinkOptions blinks;
  std::string Check() const;
};

struct Detection {
  std::vector<SampleClass> labels;   // one per sample
  std::vector<ViewingEvent> events;  // fixations, saccades, pursuits and blinks, by start time
  std::string method;                // "ivt", "idt", "ivdt", "adaptive" or "dwell", for sidecars
  // Where the recording is at or past the detector's limits, for a person to read: heavy data loss,
  // clock steps back or pauses (events split there), a sampling rate too slow for the velocity
  // window, the median filter or the shortest event. Empty when none applies.
  std::vector<std::string> warnings;
};

Detection DetectIvt(const GazeAngles& angles, const Recording& recording, const IvtOptions& options);
Detection DetectIdt(const GazeAngles& angles, const Recording& recording, const IdtOptions& options);
Detection DetectIvdt(const GazeAngles& angles, const Recording& recording, const IvdtOptions& options);
Detection DetectAdaptive(const GazeAngles& angles, const Recording& recording,
                         const AdaptiveOptions& options);
// Dwell mode: every valid sample becomes a fixation event of one sample period.
Detection Dwell(const GazeAngles& angles, const Recording& recording);

// A whole detector setting: method, its options and the gaze angles it classifies.
struct DetectorConfig {
  std::string method = "ivt";  // ivt, idt, ivdt, adaptive or dwell
  std::string preset;          // the preset it started from, if any
  IvtOptions ivt;
  IdtOptions idt;
  IvdtOptions ivdt;
  AdaptiveOptions adaptive;
  AngleOptions angles;
};

// Presets, each citing its source (docs/fixations.md):
//   tobii-ivt      I-VT, 30°/s, Tobii defaults (Olsen 2012)
//   tobii-glasses  I-VT, 100°/s (Tobii Pro Lab's default for the glasses)
//   pupil-3d       I-DT, 1.5°, 80-220 ms (Pupil Player's 3D fixation detector defaults)
//   vr-idt         I-DT, 1°, 250 ms (Llanes-Jurado et al. 2020)
//   salvucci       I-DT, 1°, 100 ms (Salvucci & Goldberg 2000)
//   ivdt           I-VDT, 70°/s, 1.35°, 110 ms (Komogortsev & Karpov 2013): labels smooth pursuit
//   ivdt-pursuit   I-VDT, 50°/s, 1°, 150 ms: tuned on the Andersson et al. (2017) development dots
//   remodnav       adaptive, REMoDNaV's defaults (Dar, Wagner & Hanke 2021): PSO and pursuit
//   nh2010         adaptive, Nyström & Holmqvist (2010): mean + 6 SD, glissades, no pursuit
//   adaptive-static  adaptive for static stimuli (pictures): no pursuit; chosen on the benchmark's pictures
//   adaptive-moving  adaptive for moving stimuli: pursuit above 1.5°/s or half the recording's pursuit
//                    speed; chosen on the benchmark's dots
struct Preset {
  std::string name, source;
  DetectorConfig config;
};
const std::vector<Preset>& Presets();
// The preset named `name`, or an error listing the names.
Result<Preset> FindPreset(const std::string& name);
// Sets one option of the configured method by key ("threshold_deg_s=50", "gap_fill=false",
// "blinks.margin_ms=20"); an error names the key and what was expected, or lists the method's keys.
Status SetOption(const std::string& assignment, DetectorConfig* config);
// Every option of the configured method and its value, by SetOption key, sorted ("blinks.margin_ms",
// "threshold_deg_s" -> "30"; flags "true"/"false"), for sidecars and reports.
std::vector<std::pair<std::string, std::string>> OptionValues(const DetectorConfig& config);
// `method` may be empty when a preset gives it; `assignments` are SetOption() strings applied in
// order on top of the preset. Errors name the bad method, preset or key.
Result<DetectorConfig> MakeDetectorConfig(const std::string& method, const std::string& preset,
                                          const std::vector<std::string>& assignments);
// Computes the gaze angles and runs the configured detector.
Result<Detection> Detect(const Recording& recording, const DetectorConfig& config);

// Labels runs of invalid samples as blinks (BlinkOptions), marks the margins; used by every detector.
void LabelBlinks(const GazeAngles& angles, const BlinkOptions& options, std::vector<SampleClass>* labels);
// Turns runs of labels into events, with the paper's tuple from the recording. `starts` (ascending
// sample indices) splits a run where a detector emitted two adjacent events of the same class
// (I-DT's maximum duration); a run is also split where time steps back or jumps by more than
// `max_step` (a recording pause: no event spans one). max_step 0: no limit.
std::vector<ViewingEvent> BuildEvents(const GazeAngles& angles, const Recording& recording,
                                      const std::vector<SampleClass>& labels,
                                      const std::vector<std::size_t>& starts = {}, Duration max_step = 0);

}  // namespace regard::fixations
