// NumPy's .npy files of one dimension (Pupil's world_timestamps.npy), read with every declared
// length checked against the file (internal to tracking/).
#pragma once

#include <string_view>
#include <vector>

#include "regard/core/status.h"

namespace regard::tracking::internal {

// The values of a one-dimensional little-endian float64 ('<f8') or float32 ('<f4') array in C order,
// from the file's bytes; `name` is for messages. Errors say what was expected: the magic, a version
// 1–3 header, its 'descr', 'fortran_order' and 'shape', and a data length that matches the shape.
Result<std::vector<double>> ParseNpy(std::string_view bytes, std::string_view name);

}  // namespace regard::tracking::internal
