// Viewing events between C++ and Python: a dict of events.tsv's columns (numpy arrays for numbers,
// lists of str or None for text), in events.tsv's order, and back.
#pragma once

#include <string>
#include <vector>

#include "convert.h"
#include "regard/core/viewing_event.h"

namespace regard::python {

// onset counts from `recording_start` (the recording's first sample), as events.tsv's does.
py::dict EventsToColumns(const std::vector<ViewingEvent>& events, Timestamp recording_start);
// The events of a dict (or DataFrame) of those columns; trial_type, first_sample, last_sample,
// start_ns and duration_ns are needed, the rest default to "not known". Errors name `what`, the
// row and the column.
std::vector<ViewingEvent> ColumnsToEvents(const py::dict& columns, const std::string& what);

}  // namespace regard::python
