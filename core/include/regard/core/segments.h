// Trials and conditions: a recording's segments, each a span on the recording's clock with its
// trial's name and the condition it was run in. Viewing events know theirs (ViewingEvent::trial,
// ::condition, by the event's start), and studies group and compare by them. Segments come from the
// recording's own markers or messages (EyeLink MSG, Tobii sync-port events), from a label column
// of a delimited file (Unity or Pico logs: one value per sample), from a trials table, or as fixed
// windows.
#pragma once

#include <string>
#include <vector>

#include "regard/core/recording.h"
#include "regard/core/status.h"
#include "regard/core/time.h"

namespace regard {

struct Segment {
  std::string trial;             // its name, unique in the recording
  std::string condition;         // "" where the study has none
  Timestamp start = 0, end = 0;  // [start, end), on the recording's clock
};

// Trials from markers. Patterns are ECMAScript regular expressions searched in Marker::text; the
// first capture group of `start` names the trial (without one: 1, 2, ... in order).
struct MarkerTrials {
  std::string start;      // a trial starts at each marker that matches (required)
  std::string end;        // ... and ends at the next that matches; "": where the next starts, or the recording ends
  std::string condition;  // the first marker inside the trial that matches gives the condition (group 1, or the
                          // whole match); a trial without one gets ""; "": no conditions
  std::string kind;       // only markers of this Marker::kind ("message", "sync_in", ...); "": any
};

// The trials `options` find among `markers` (in time order) of a recording that ends at
// `recording_end`. A start inside an open trial closes it there (and says so in `warnings`, if
// given); a trial name met twice gets "#2", "#3". An invalid pattern is an error naming it.
Result<std::vector<Segment>> SegmentsFromMarkers(const std::vector<Marker>& markers, const MarkerTrials& options,
                                                 Timestamp recording_end, std::vector<std::string>* warnings = nullptr);

// Trials from a per-sample label channel: each run of one non-empty value is a trial named by the
// value (a value met again: "#2", ...), from its first sample's time to the next sample's after
// its last one (the recording's end for the last). `times` are the samples' (Recording::samples).
std::vector<Segment> SegmentsFromLabels(const SampleLabels& labels, const std::vector<Timestamp>& times,
                                        Timestamp recording_end);

// Windows of `window` from `start` to `end` (the last one shorter), named 1, 2, ...
std::vector<Segment> FixedWindows(Timestamp start, Timestamp end, Duration window);

// "" if `segments` are in time order, each of positive length, not overlapping, their names unique;
// else the first problem, with the trials' names and times (seconds after `origin`).
std::string CheckSegments(const std::vector<Segment>& segments, Timestamp origin = 0);

// The index of the segment holding t, or -1 (`segments` as CheckSegments wants them).
int SegmentAt(const std::vector<Segment>& segments, Timestamp t);

}  // namespace regard
