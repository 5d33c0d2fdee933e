// Viewing events (the event model of viewing_event.h) as a BIDS-style events.tsv, written
// atomically and read back losslessly. The 45 columns, in order:
//   onset, duration (s from the recording's first sample), trial_type (fixation, saccade, pso —
//   a post-saccadic oscillation —, pursuit, blink), first_sample, last_sample (0-based, inclusive), start_ns, duration_ns (exact), frame
//   (head, world), direction_x/y/z, dispersion_deg, por_x/y/z (the point of regard, world, m),
//   object, left_origin_x/y/z, left_direction_x/y/z, right_origin_x/y/z, right_direction_x/y/z (the
//   eyes, head frame, m and unit), head_tx/ty/tz, head_qw/qx/qy/qz (world_from_head), uv_u/v,
//   local_x/y/z (where on the object), depth_m, depth_sigma_m, por_status (PorStatus's names),
//   trial, condition (the trial the event starts in).
// Missing values are "n/a"; numbers are written in the shortest form that reads back to the same
// double. Files of earlier versions still read: without trial and condition (43 columns), and
// without uv_u … por_status (35).
#pragma once

#include <filesystem>
#include <vector>

#include "regard/core/status.h"
#include "regard/core/viewing_event.h"

namespace regard {

// Writes to a temporary file beside `path`, then renames it, so an interrupted write never leaves
// a half file. `recording_start` is the time of the recording's first sample (onset 0).
Status WriteEventsTsv(const std::vector<ViewingEvent>& events, Timestamp recording_start,
                      const std::filesystem::path& path);

// Errors name the file, the line and the column.
Result<std::vector<ViewingEvent>> ReadEventsTsv(const std::filesystem::path& path);

}  // namespace regard
