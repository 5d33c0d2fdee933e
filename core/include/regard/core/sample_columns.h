// A recording's samples as flat, named columns: what `regard samples` writes as a table and what the
// Python module hands to pandas (as views, without copying). In this order:
//   time_ns (int64, the recording's clock);
//   per signal present (left, right, combined): <eye>_status (SampleStatus, one byte), then the
//     fields it records: <eye>_origin_x/y/z (m, head frame), <eye>_direction_x/y/z (unit, head
//     frame), <eye>_plane_x/y (RecordingInfo::plane), <eye>_pupil (RecordingInfo::pupil_unit),
//     <eye>_openness (0 closed .. 1 open) — float32, NaN where not given;
//   vendor_por_x/y/z (the vendor's 3D point of regard, head frame, m) and confidence, where given;
//   label_<name> per label channel (uint32 codes into its dictionary; 0 is "" — no label).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/recording.h"

namespace regard {

struct SampleColumn {
  enum class Kind : std::uint8_t {
    kTime,    // std::int64_t
    kStatus,  // SampleStatus (one byte)
    kFloat,   // float
    kLabel,   // std::uint32_t codes into `dictionary`
  };
  std::string name;
  Kind kind = Kind::kFloat;
  // The first sample's value and the bytes from one sample's to the next (a field of a Vec3f column
  // is 12 bytes apart). Points into the recording, which must outlive the column.
  const void* data = nullptr;
  std::size_t stride = 0;
  std::size_t size = 0;
  const std::vector<std::string>* dictionary = nullptr;  // kLabel: the label's values

  template <class T>
  T at(std::size_t i) const {
    return *reinterpret_cast<const T*>(static_cast<const char*>(data) + i * stride);
  }
};

std::vector<SampleColumn> SampleColumns(const Recording& recording);

}  // namespace regard
