// Agreement between a detector and a reference (human coders' per-sample labels or event lists):
// sample-level Cohen's kappa per class, and event-level F1 with the matching of Hooge et al.
// (2018): each reference event is matched to the earliest overlapping detected event of the same
// class that no other reference event took.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "regard/core/recording.h"
#include "regard/fixations/detect.h"

namespace regard::fixations {

// Cohen's kappa of "class c" against "anything else" over the samples both label (NaN when
// undefined: every sample in one class in both). Samples where either side is kUnclassified are
// counted as "else".
double CohensKappa(const std::vector<SampleClass>& reference, const std::vector<SampleClass>& detected,
                   SampleClass c);

struct Interval {
  std::int64_t first = 0, last = 0;  // sample indices, inclusive
};
// Runs of class c.
std::vector<Interval> RunsOf(const std::vector<SampleClass>& labels, SampleClass c);

struct EventMatch {
  std::int64_t reference = 0, detected = 0, matched = 0;
  double precision = kNaN, recall = kNaN, f1 = kNaN;
  // Root-mean-square onset and offset differences of matched events, in samples.
  double onset_rms_samples = kNaN, offset_rms_samples = kNaN;
};
EventMatch MatchEvents(const std::vector<Interval>& reference, const std::vector<Interval>& detected);

// Per-sample classes from a label channel, by the value -> class table given (values not in it
// are kUnclassified). The Andersson et al. (2017) coding is AnderssonClasses().
std::vector<SampleClass> ClassesFromLabels(const SampleLabels& labels,
                                           const std::map<std::string, SampleClass>& table);
// 1 fixation, 2 saccade, 3 post-saccadic oscillation, 4 smooth pursuit, 5 blink, 6 undefined (->
// unclassified).
const std::map<std::string, SampleClass>& AnderssonClasses();

// Sample intervals of the vendor's events of `kind` (of `eye`, or all for kCombined), one per event
// even where events touch (Pupil splits long fixations at its maximum duration).
std::vector<Interval> VendorIntervals(const Recording& recording, EventKind kind, Eye eye = Eye::kCombined);
// Sample intervals of a detection's events of `kind`.
std::vector<Interval> EventIntervals(const std::vector<ViewingEvent>& events, EventKind kind);

// Per-sample classes from event intervals of a recording's vendor events (EFIX, Pupil fixations):
// samples whose time lies in [start, end] of an event of `kind` get `cls`.
std::vector<SampleClass> ClassesFromVendorEvents(const Recording& recording, EventKind kind, SampleClass cls,
                                                 Eye eye = Eye::kCombined);

// What a detection is compared with (`regard agreement`, regard.agreement in Python): one class per
// sample, and the reference's events — the vendor's fixation list, an events file's events, or
// (neither set) the runs of the labels.
struct AgreementReference {
  std::vector<SampleClass> labels;                        // one per sample of the recording
  std::optional<std::vector<Interval>> vendor_fixations;  // VendorReference
  std::optional<std::vector<ViewingEvent>> events;        // EventsReference
};
// Human labels: the recording's label channel `column`, coded as Andersson et al. (2017): 1
// fixation, 2 saccade, 3 PSO, 4 pursuit, 5 blink. An error names the file and the column.
Result<AgreementReference> LabelReference(const Recording& recording, const std::string& column);
// The vendor's own fixation events (EyeLink EFIX, Pupil fixations): per eye where the vendor splits
// events by eye, the first recorded eye's.
AgreementReference VendorReference(const Recording& recording);
// An events file's events (`name` in messages): an event outside the recording's samples is an error.
Result<AgreementReference> EventsReference(const Recording& recording, std::vector<ViewingEvent> events,
                                           const std::string& name);

// One class's agreement: sample-wise Cohen's kappa, the share of the reference's samples that the
// detection gives the same class, and the events matched (Hooge et al. 2018's event F1). Events as
// detected: adjacent fixations stay apart.
struct ClassAgreement {
  SampleClass cls = SampleClass::kFixation;
  double kappa = kNaN;
  std::int64_t reference_samples = 0;
  double reference_samples_agreeing = kNaN;
  EventMatch events;
};
// Each class the reference has samples of, in the order fixation, saccade, PSO, pursuit, blink.
std::vector<ClassAgreement> Agree(const AgreementReference& reference, const Detection& detection);

}  // namespace regard::fixations
