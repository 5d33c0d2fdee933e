// Viewing events as a BIDS-style events.tsv, written atomically and read back losslessly.
//
// Columns: onset (s from the recording's first sample), duration (s), trial_type (fixation,
// saccade, pursuit, blink), first_sample, last_sample (0-based, inclusive), then start_ns and
// duration_ns (exact), frame, direction_x/y/z, dispersion_deg, por_x/y/z, object, the eyes
// (left_/right_ origin_x/y/z in metres and direction_x/y/z, head frame) and the head pose
// (head_tx/ty/tz, head_qw/qx/qy/qz: world_from_head), where on the object (uv_u/v, local_x/y/z),
// depth_m, depth_sigma_m, por_status, and the trial and condition it starts in. Missing values are "n/a"; numbers are
// written in the shortest form that reads back to the same double.
#pragma once

#include <filesystem>
#include <vector>

#include "regard/core/status.h"
#include "regard/core/viewing_event.h"

namespace regard::fixations {

// Writes to a temporary file beside `path`, then renames it, so an interrupted write never leaves
// a half file. `recording_start` is the time of the recording's first sample (onset 0).
Status WriteEventsTsv(const std::vector<ViewingEvent>& events, Timestamp recording_start,
                      const std::filesystem::path& path);

// Errors name the file, the line and the column.
Result<std::vector<ViewingEvent>> ReadEventsTsv(const std::filesystem::path& path);

}  // namespace regard::fixations
