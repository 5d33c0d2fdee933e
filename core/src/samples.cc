#include "regard/core/samples.h"

#include "regard/core/status.h"

namespace regard {

TimeIndex::TimeIndex(const std::vector<Timestamp>& time) : time_(time) {
  if (std::is_sorted(time.begin(), time.end())) return;
  order_.resize(time.size());
  for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
  std::stable_sort(order_.begin(), order_.end(),
                   [&](std::size_t a, std::size_t b) { return time[a] < time[b]; });
}

void GazeSamples::Configure(Eye e, unsigned fields) {
  EyeColumns& c = eyes_[static_cast<int>(e)];
  const std::size_t n = size();
  if (!c.present) c.status.assign(n, SampleStatus::kNotRecorded);
  c.present = true;
  const unsigned added = fields & ~c.fields;
  c.fields |= fields;
  if (added & field::kOrigin) c.origin.assign(n, kNaN3f);
  if (added & field::kDirection) c.direction.assign(n, kNaN3f);
  if (added & field::kPlane) c.plane.assign(n, kNaN2f);
  if (added & field::kPupil) c.pupil.assign(n, kNaNf);
  if (added & field::kOpenness) c.openness.assign(n, kNaNf);
}

void GazeSamples::ConfigureExtras(bool point_of_regard, bool confidence) {
  if (point_of_regard && !has_por_) por_.assign(size(), kNaN3f);
  if (confidence && !has_confidence_) confidence_.assign(size(), kNaNf);
  has_por_ = has_por_ || point_of_regard;
  has_confidence_ = has_confidence_ || confidence;
}

void GazeSamples::Reserve(std::size_t n) {
  time_.reserve(n);
  for (EyeColumns& c : eyes_) {
    if (!c.present) continue;
    c.status.reserve(n);
    if (c.has(field::kOrigin)) c.origin.reserve(n);
    if (c.has(field::kDirection)) c.direction.reserve(n);
    if (c.has(field::kPlane)) c.plane.reserve(n);
    if (c.has(field::kPupil)) c.pupil.reserve(n);
    if (c.has(field::kOpenness)) c.openness.reserve(n);
  }
  if (has_por_) por_.reserve(n);
  if (has_confidence_) confidence_.reserve(n);
}

void GazeSamples::Append(const GazeSample& s) {
  time_.push_back(s.time);
  for (int e = 0; e < kNumEyes; ++e) {
    EyeColumns& c = eyes_[e];
    if (!c.present) continue;
    const EyeSample& x = s.eyes[static_cast<std::size_t>(e)];
    c.status.push_back(x.status);
    if (c.fields & field::kOrigin) c.origin.push_back(x.origin);
    if (c.fields & field::kDirection) c.direction.push_back(x.direction);
    if (c.fields & field::kPlane) c.plane.push_back(x.plane);
    if (c.fields & field::kPupil) c.pupil.push_back(x.pupil);
    if (c.fields & field::kOpenness) c.openness.push_back(x.openness);
  }
  if (has_por_) por_.push_back(s.point_of_regard);
  if (has_confidence_) confidence_.push_back(s.confidence);
}

GazeSample GazeSamples::operator[](std::size_t i) const {
  REGARD_CHECK(i < size());
  GazeSample s;
  s.time = time_[i];
  for (int e = 0; e < kNumEyes; ++e) {
    const EyeColumns& c = eyes_[e];
    if (!c.present) continue;
    EyeSample& x = s.eyes[static_cast<std::size_t>(e)];
    x.status = c.status[i];
    if (!c.origin.empty()) x.origin = c.origin[i];
    if (!c.direction.empty()) x.direction = c.direction[i];
    if (!c.plane.empty()) x.plane = c.plane[i];
    if (!c.pupil.empty()) x.pupil = c.pupil[i];
    if (!c.openness.empty()) x.openness = c.openness[i];
  }
  if (has_por_) s.point_of_regard = por_[i];
  if (has_confidence_) s.confidence = confidence_[i];
  return s;
}

void GazeSamples::SetStatus(std::size_t i, Eye e, SampleStatus s) {
  EyeColumns& c = eyes_[static_cast<int>(e)];
  REGARD_CHECK(c.present && i < size());
  c.status[i] = s;
}

namespace {
template <class T>
void Gather(std::vector<T>* v, const std::vector<std::size_t>& idx) {
  if (v->empty()) return;
  std::vector<T> out;
  out.reserve(idx.size());
  for (std::size_t i : idx) out.push_back((*v)[i]);
  *v = std::move(out);
}
}  // namespace

void GazeSamples::Select(const std::vector<std::size_t>& indices) {
  for (std::size_t i : indices) REGARD_CHECK(i < size());
  Gather(&time_, indices);
  for (EyeColumns& c : eyes_) {
    Gather(&c.status, indices);
    Gather(&c.origin, indices);
    Gather(&c.direction, indices);
    Gather(&c.plane, indices);
    Gather(&c.pupil, indices);
    Gather(&c.openness, indices);
  }
  Gather(&por_, indices);
  Gather(&confidence_, indices);
}

std::size_t GazeSamples::bytes() const {
  std::size_t b = time_.capacity() * sizeof(Timestamp) + por_.capacity() * sizeof(Vec3f) +
                  confidence_.capacity() * sizeof(float);
  for (const EyeColumns& c : eyes_)
    b += c.status.capacity() + (c.origin.capacity() + c.direction.capacity()) * sizeof(Vec3f) +
         c.plane.capacity() * sizeof(Vec2f) + (c.pupil.capacity() + c.openness.capacity()) * sizeof(float);
  return b;
}

}  // namespace regard
