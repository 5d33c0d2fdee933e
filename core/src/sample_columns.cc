#include "regard/core/sample_columns.h"

namespace regard {

std::vector<SampleColumn> SampleColumns(const Recording& recording) {
  using Kind = SampleColumn::Kind;
  const GazeSamples& s = recording.samples;
  std::vector<SampleColumn> out;
  auto add = [&](std::string name, Kind kind, const void* data, std::size_t stride,
                 const std::vector<std::string>* dictionary = nullptr) {
    out.push_back({std::move(name), kind, data, stride, s.size(), dictionary});
  };
  add("time_ns", Kind::kTime, s.time().data(), sizeof(Timestamp));
  static const char kAxes[] = "xyz";
  for (int e = 0; e < kNumEyes; ++e) {
    const EyeColumns& c = s.eye(static_cast<Eye>(e));
    if (!c.present) continue;
    const std::string prefix = std::string(ToString(static_cast<Eye>(e))) + "_";
    static_assert(sizeof(SampleStatus) == 1);
    add(prefix + "status", Kind::kStatus, c.status.data(), sizeof(SampleStatus));
    auto vec = [&](const std::string& field, const float* first, int dims, std::size_t stride) {
      for (int k = 0; k < dims; ++k) add(prefix + field + "_" + kAxes[k], Kind::kFloat, first + k, stride);
    };
    if (!c.origin.empty()) vec("origin", &c.origin[0].x, 3, sizeof(Vec3f));
    if (!c.direction.empty()) vec("direction", &c.direction[0].x, 3, sizeof(Vec3f));
    if (!c.plane.empty()) vec("plane", &c.plane[0].x, 2, sizeof(Vec2f));
    if (!c.pupil.empty()) add(prefix + "pupil", Kind::kFloat, c.pupil.data(), sizeof(float));
    if (!c.openness.empty()) add(prefix + "openness", Kind::kFloat, c.openness.data(), sizeof(float));
  }
  if (s.has_point_of_regard() && !s.point_of_regard().empty())
    for (int k = 0; k < 3; ++k)
      add(std::string("vendor_por_") + kAxes[k], Kind::kFloat, &s.point_of_regard()[0].x + k, sizeof(Vec3f));
  if (!s.confidence().empty()) add("confidence", Kind::kFloat, s.confidence().data(), sizeof(float));
  for (const SampleLabels& l : recording.labels)
    add("label_" + l.name, Kind::kLabel, l.codes.data(), sizeof(std::uint32_t), &l.dictionary);
  return out;
}

}  // namespace regard
