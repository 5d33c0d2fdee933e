// Trials and conditions in a study: where each participant's come from (participants[].trials,
// docs/study-file.md) and the trials table. A recording's trials are core Segments; its viewing
// events are tagged with theirs, and the tables and textures are per trial and condition.
#pragma once

#include <string>
#include <vector>

#include "regard/core/recording.h"
#include "regard/core/segments.h"
#include "regard/core/status.h"

namespace regard::studies {

// One row of a trials table: a CSV with the columns participant, trial, start_s, end_s and,
// optionally, condition (in any order; other columns are ignored).
struct TrialRow {
  std::string participant, trial, condition;
  double start_s = 0, end_s = 0;
  int line = 0;  // in the table (1-based), for messages
};

// Every row of the table; errors name the file, the line and the column. A participant's trial
// named twice, or a row that ends before it starts, is an error.
Result<std::vector<TrialRow>> ReadTrialsTable(const std::string& path);

struct TrialSource {
  enum class Kind { kNone, kMarkers, kTable, kLabels, kWindows };
  Kind kind = Kind::kNone;
  MarkerTrials markers;          // kMarkers: the recording's markers or messages
  std::string table;             // kTable: the table (resolved); its rows for this participant:
  std::vector<TrialRow> rows;    //   their times are seconds from the recording's first sample ...
  bool recording_clock = false;  // ... or, with this, seconds on the recording's own clock
  std::string labels;            // kLabels: the name of a label column (a delimited file's `labels:`)
  double window_s = 0;           // kWindows: windows of this length from the recording's start
};

// The recording's trials as `source` says, in time order, checked (CheckSegments): an error names
// the participant's source and what is wrong (an unknown label column lists those there are).
// kNone: none.
Result<std::vector<Segment>> SegmentRecording(const Recording& recording, const TrialSource& source);

}  // namespace regard::studies
