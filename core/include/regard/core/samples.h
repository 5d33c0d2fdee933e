// GazeSamples: the gaze samples of a recording, stored column by column.
//
// Each signal (left eye, right eye, combined) stores only the fields its tracker gives — an EyeLink
// monocular file keeps time, one status, a 2D position and a pupil size (21 bytes a sample), not the
// 160 bytes of a full GazeSample — so a multi-gigabyte log fits in memory, and the hot loops of later
// layers run over flat arrays (time(), eye(e).direction, ...).
//
// Readers declare the fields once (Configure), then Append() whole GazeSamples; unconfigured fields
// are dropped. operator[] gathers one GazeSample back, with NaN / kNotRecorded where a field or a
// signal is absent.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/time.h"

namespace regard {

// Which gaze signal: each eye, or the vendor's combined (cyclopean) signal where it gives one —
// the only signal of trackers without per-eye rays (Pupil Invisible, Pico's combined ray, a
// monocular screen tracker whose eye is not documented).
enum class Eye : std::uint8_t { kLeft = 0, kRight = 1, kCombined = 2 };
inline constexpr int kNumEyes = 3;
const char* ToString(Eye eye);

// Why a sample of one eye carries no usable gaze. kValid means it does.
enum class SampleStatus : std::uint8_t {
  kValid = 0,
  kNotRecorded,    // this eye (or the combined signal) is not in this sample at all
  kLoss,           // the tracker lost the eye (vendor flag, missing values, (0,0) coding)
  kBlink,          // inside a blink (vendor blink event or flag)
  kClosed,         // eyelid openness below the reader's threshold
  kLowConfidence,  // vendor confidence below IngestOptions::min_confidence
  kOutOfRange,     // values outside what the device can produce (e.g. off-screen, non-unit direction)
  kNotWorn,        // the wearable reports it was not worn
  kVendorInvalid,  // the vendor's status or validity code says invalid, without saying why
};
inline constexpr int kNumSampleStatus = 9;
const char* ToString(SampleStatus status);

// One eye at one instant.
struct EyeSample {
  Vec3f origin = kNaN3f;     // eye position in the head frame, metres (NaN where not given)
  Vec3f direction = kNaN3f;  // unit gaze direction in the head frame (NaN where not given)
  Vec2f plane = kNaN2f;      // 2D gaze on RecordingInfo::plane (NaN where not given)
  float pupil = kNaNf;       // pupil size in RecordingInfo::pupil_unit
  float openness = kNaNf;    // eyelid openness, 0 closed .. 1 open
  SampleStatus status = SampleStatus::kNotRecorded;

  bool valid() const { return status == SampleStatus::kValid; }
};

// One gaze sample: both eyes and the combined signal at one timestamp.
struct GazeSample {
  Timestamp time = 0;
  std::array<EyeSample, kNumEyes> eyes{};
  Vec3f point_of_regard = kNaN3f;  // vendor's 3D point of regard in the head frame, metres
  float confidence = kNaNf;        // vendor confidence 0..1 where given

  EyeSample& eye(Eye e) { return eyes[static_cast<int>(e)]; }
  const EyeSample& eye(Eye e) const { return eyes[static_cast<int>(e)]; }
};

// The fields a signal can carry, as bits for GazeSamples::Configure.
namespace field {
inline constexpr unsigned kOrigin = 1, kDirection = 2, kPlane = 4, kPupil = 8, kOpenness = 16;
inline constexpr unsigned kRay = kOrigin | kDirection;
}  // namespace field

// One signal's columns: `status` has one entry per sample when the signal is present; each other
// column is either empty (the field is not recorded) or has one entry per sample.
struct EyeColumns {
  unsigned fields = 0;
  bool present = false;
  std::vector<SampleStatus> status;
  std::vector<Vec3f> origin, direction;
  std::vector<Vec2f> plane;
  std::vector<float> pupil, openness;

  bool has(unsigned f) const { return (fields & f) == f; }
  bool valid(std::size_t i) const { return present && status[i] == SampleStatus::kValid; }
};

// Finds the samples inside a time interval: binary search when the times are sorted (the usual
// case), else through an index sorted once — O(log n + matches) per query either way.
class TimeIndex {
 public:
  explicit TimeIndex(const std::vector<Timestamp>& time);
  // Calls fn(i) for each sample index i with start <= time[i] <= end (in time order).
  template <class Fn>
  void ForEachIn(Timestamp start, Timestamp end, Fn&& fn) const {
    if (order_.empty()) {
      auto lo = std::lower_bound(time_.begin(), time_.end(), start);
      for (auto it = lo; it != time_.end() && *it <= end; ++it)
        fn(static_cast<std::size_t>(it - time_.begin()));
      return;
    }
    auto lo = std::lower_bound(order_.begin(), order_.end(), start,
                               [&](std::size_t i, Timestamp t) { return time_[i] < t; });
    for (auto it = lo; it != order_.end() && time_[*it] <= end; ++it) fn(*it);
  }

 private:
  const std::vector<Timestamp>& time_;
  std::vector<std::size_t> order_;  // empty when time_ is sorted
};

class GazeSamples {
 public:
  // Declares the signal `e` present with `fields` (bits of regard::field); calling it again adds
  // fields. Samples appended before get kNotRecorded / NaN in what is added (an EyeLink file whose
  // later blocks record another eye).
  void Configure(Eye e, unsigned fields);
  // Declares the per-sample extras (added the same way).
  void ConfigureExtras(bool point_of_regard, bool confidence);

  void Reserve(std::size_t n);
  // Appends the configured fields of `s`.
  void Append(const GazeSample& s);

  std::size_t size() const { return time_.size(); }
  bool empty() const { return time_.empty(); }
  // Gathers sample i (by value); absent fields are NaN, absent signals kNotRecorded.
  GazeSample operator[](std::size_t i) const;
  GazeSample front() const { return (*this)[0]; }
  GazeSample back() const { return (*this)[size() - 1]; }

  const std::vector<Timestamp>& time() const { return time_; }
  const EyeColumns& eye(Eye e) const { return eyes_[static_cast<int>(e)]; }
  bool has(Eye e) const { return eye(e).present; }
  bool has_point_of_regard() const { return has_por_; }
  const std::vector<Vec3f>& point_of_regard() const { return por_; }
  const std::vector<float>& confidence() const { return confidence_; }

  // Changes the status of signal e in sample i (the signal must be present).
  void SetStatus(std::size_t i, Eye e, SampleStatus s);
  // The columns of signal e for a reader or a repair to change in place; keep every column's size.
  EyeColumns& mutable_eye(Eye e) { return eyes_[static_cast<int>(e)]; }
  // Keeps the samples at `indices`, in that order (a permutation or an ascending subset).
  void Select(const std::vector<std::size_t>& indices);

  // Bytes held by the columns (capacity, not size).
  std::size_t bytes() const;

  // Forward iteration by value: for (const GazeSample& s : samples) ...
  class Iterator {
   public:
    Iterator(const GazeSamples* s, std::size_t i) : s_(s), i_(i) {}
    GazeSample operator*() const { return (*s_)[i_]; }
    Iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator!=(const Iterator& o) const { return i_ != o.i_; }

   private:
    const GazeSamples* s_;
    std::size_t i_;
  };
  Iterator begin() const { return {this, 0}; }
  Iterator end() const { return {this, size()}; }

 private:
  std::vector<Timestamp> time_;
  std::array<EyeColumns, kNumEyes> eyes_{};
  bool has_por_ = false, has_confidence_ = false;
  std::vector<Vec3f> por_;
  std::vector<float> confidence_;
};

}  // namespace regard
