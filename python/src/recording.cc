// regard.read() and the Recording it returns: the sample columns as numpy views of the C++ columns
// (no copy; the views keep the recording alive), the recording's description and its quality.
#include <cmath>
#include <nlohmann/json.hpp>

#include "bindings.h"
#include "regard/core/sample_columns.h"
#include "regard/ingest/ingest.h"
#include "regard/ingest/quality.h"

namespace regard::python {
namespace {

ingest::AnomalyPolicy Policy(const std::string& name, const std::string& key, bool repair_allowed) {
  if (name == "warn") return ingest::AnomalyPolicy::kWarn;
  if (name == "error") return ingest::AnomalyPolicy::kError;
  if (name == "repair" && repair_allowed) return ingest::AnomalyPolicy::kRepair;
  Throw(InvalidArgument(key + ": expected " + (repair_allowed ? "warn, error or repair" : "warn or error") +
                        ", got '" + name + "'"));
}

ingest::IngestOptions Options(const std::string& format, const std::string& mapping,
                              const std::string& on_malformed, double min_confidence, double closed_openness,
                              const py::object& screen, bool companions, const std::string& non_monotonic,
                              const std::string& duplicates, const std::string& clock_jumps) {
  ingest::IngestOptions o;
  o.format = format;
  o.mapping_file = mapping;
  if (on_malformed == "skip") {
    o.on_malformed = ingest::MalformedRowPolicy::kSkip;
  } else if (on_malformed != "error") {
    Throw(InvalidArgument("on_malformed: expected 'error' or 'skip', got '" + on_malformed + "'"));
  }
  o.skip_advice = "on_malformed='skip'";
  o.min_confidence = min_confidence;
  o.closed_openness = closed_openness;
  o.read_companions = companions;
  o.timestamps.non_monotonic = Policy(non_monotonic, "non_monotonic", true);
  o.timestamps.duplicates = Policy(duplicates, "duplicates", true);
  o.timestamps.clock_jumps = Policy(clock_jumps, "clock_jumps", false);
  if (!screen.is_none()) {
    const auto d = screen.cast<py::dict>();
    auto get = [&](const char* key) {
      if (!d.contains(key))
        Throw(InvalidArgument(std::string("screen: needs width_m, height_m, width_px, height_px and "
                                          "distance_m; '") +
                              key + "' is missing"));
      return d[key].cast<double>();
    };
    ScreenGeometry g{get("width_m"), get("height_m"), static_cast<int>(get("width_px")),
                     static_cast<int>(get("height_px")), get("distance_m")};
    if (!g.valid()) Throw(InvalidArgument("screen: every size and the distance must be positive"));
    o.screen = g;
  }
  if (std::string e = o.Check(); !e.empty()) Throw(InvalidArgument(e));
  return o;
}

py::object Number(double v) { return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none()); }

py::dict Info(const RecordingInfo& i) {
  py::dict d;
  d["format"] = i.format;
  d["device"] = i.device;
  d["source_file"] = i.source_file;
  d["clock"] = i.clock;
  d["declared_rate_hz"] = Number(i.declared_rate_hz);
  d["pupil_unit"] = i.pupil_unit;
  d["plane"] = ToString(i.plane);
  if (i.screen) {
    d["screen"] =
        py::dict(py::arg("width_m") = i.screen->width_m, py::arg("height_m") = i.screen->height_m,
                 py::arg("width_px") = i.screen->width_px, py::arg("height_px") = i.screen->height_px,
                 py::arg("distance_m") = i.screen->distance_m);
  } else {
    d["screen"] = py::none();
  }
  d["head_frame"] = i.head_frame;
  d["imu_frame"] = i.imu_frame;
  d["conversions"] = i.conversions;
  d["warnings"] = i.warnings;
  return d;
}

// The sample columns (core/sample_columns.h) as (name, numpy view, kind, categories): kind
// "time", "status" (codes into STATUS_NAMES), "float" or "label" (codes into `categories`).
py::list Columns(const Recording& rec, py::handle owner) {
  py::list out;
  for (const SampleColumn& c : SampleColumns(rec)) {
    switch (c.kind) {
      case SampleColumn::Kind::kTime:
        out.append(py::make_tuple(c.name,
                                  View(static_cast<const std::int64_t*>(c.data), c.size, c.stride, owner),
                                  "time", py::none()));
        break;
      case SampleColumn::Kind::kStatus:
        out.append(py::make_tuple(c.name,
                                  View(static_cast<const std::uint8_t*>(c.data), c.size, c.stride, owner),
                                  "status", py::none()));
        break;
      case SampleColumn::Kind::kFloat:
        out.append(py::make_tuple(c.name, View(static_cast<const float*>(c.data), c.size, c.stride, owner),
                                  "float", py::none()));
        break;
      case SampleColumn::Kind::kLabel:
        out.append(py::make_tuple(c.name,
                                  View(static_cast<const std::uint32_t*>(c.data), c.size, c.stride, owner),
                                  "label", py::cast(*c.dictionary)));
        break;
    }
  }
  return out;
}

py::dict Markers(const Recording& r) {
  std::vector<std::int64_t> time;
  py::list kind, text;
  for (const Marker& m : r.markers) {
    time.push_back(m.time);
    kind.append(m.kind);
    text.append(m.text);
  }
  py::dict d;
  d["time_ns"] = Owned(std::move(time));
  d["kind"] = kind;
  d["text"] = text;
  return d;
}

py::dict HeadPoses(const Recording& r) {
  std::vector<std::int64_t> time;
  std::array<std::vector<double>, 7> v;
  for (const PoseSample& p : r.head_poses) {
    time.push_back(p.time);
    const double x[7] = {p.world_from_head.translation.x, p.world_from_head.translation.y,
                         p.world_from_head.translation.z, p.world_from_head.rotation.w,
                         p.world_from_head.rotation.x,    p.world_from_head.rotation.y,
                         p.world_from_head.rotation.z};
    for (std::size_t k = 0; k < 7; ++k) v[k].push_back(x[k]);
  }
  py::dict d;
  d["time_ns"] = Owned(std::move(time));
  const char* names[7] = {"tx", "ty", "tz", "qw", "qx", "qy", "qz"};
  for (std::size_t k = 0; k < 7; ++k) d[names[k]] = Owned(std::move(v[k]));
  return d;
}

py::dict VendorEvents(const Recording& r) {
  py::list kind, eye;
  std::vector<std::int64_t> start, end, id;
  std::array<std::vector<double>, 12> v;
  for (const VendorEvent& e : r.events) {
    kind.append(ToString(e.kind));
    eye.append(ToString(e.eye));
    start.push_back(e.start);
    end.push_back(e.end);
    id.push_back(e.vendor_id);
    const double x[12] = {e.duration_ms,    e.position.x,        e.position.y,          e.end_position.x,
                          e.end_position.y, e.amplitude_deg,     e.peak_velocity_deg_s, e.pupil,
                          e.dispersion_deg, e.point_of_regard.x, e.point_of_regard.y,   e.point_of_regard.z};
    for (std::size_t k = 0; k < 12; ++k) v[k].push_back(x[k]);
  }
  py::dict d;
  d["kind"] = kind;
  d["eye"] = eye;
  d["start_ns"] = Owned(std::move(start));
  d["end_ns"] = Owned(std::move(end));
  const char* names[12] = {
      "duration_ms",    "x",     "y",     "end_x", "end_y", "amplitude_deg", "peak_velocity_deg_s", "pupil",
      "dispersion_deg", "por_x", "por_y", "por_z"};
  for (std::size_t k = 0; k < 12; ++k) d[names[k]] = Owned(std::move(v[k]));
  d["vendor_id"] = Owned(std::move(id));
  return d;
}

}  // namespace

void BindRecording(py::module_& m) {
  py::list statuses;
  for (int i = 0; i < kNumSampleStatus; ++i) statuses.append(ToString(static_cast<SampleStatus>(i)));
  m.attr("STATUS_NAMES") = py::tuple(statuses);

  py::class_<HeldRecording, std::shared_ptr<HeldRecording>>(m, "_Recording",
                                                            "A recording as regard's readers give it.")
      .def("__len__", [](const HeldRecording& r) { return r.recording.samples.size(); })
      .def_property_readonly("info", [](const HeldRecording& r) { return Info(r.recording.info); })
      .def("columns",
           [](py::object self) { return Columns(self.cast<const HeldRecording&>().recording, self); })
      .def("quality",
           [](const HeldRecording& r) {
             ingest::QualityOptions qo;
             qo.timestamps = r.timestamps;
             std::string text;
             {
               py::gil_scoped_release release;
               text = ingest::QualityJson(r.recording, ingest::MeasureQuality(r.recording, qo));
             }
             return text;
           })
      .def("markers", [](const HeldRecording& r) { return Markers(r.recording); })
      .def("head_poses", [](const HeldRecording& r) { return HeadPoses(r.recording); })
      .def("vendor_events", [](const HeldRecording& r) { return VendorEvents(r.recording); })
      .def_property_readonly("bytes", [](const HeldRecording& r) { return r.recording.samples.bytes(); });

  m.def(
      "_read",
      [](const std::string& path, const std::string& format, const std::string& mapping,
         const std::string& on_malformed, double min_confidence, double closed_openness, py::object screen,
         bool companions, const std::string& non_monotonic, const std::string& duplicates,
         const std::string& clock_jumps, py::object progress) {
        ingest::IngestOptions o = Options(format, mapping, on_malformed, min_confidence, closed_openness,
                                          screen, companions, non_monotonic, duplicates, clock_jumps);
        Progress report(std::move(progress));
        if (report.active())
          o.progress = [&report, path](std::int64_t bytes, std::int64_t expected) {
            report("reading " + path, static_cast<double>(bytes), static_cast<double>(expected));
          };
        Result<Recording> r = InvalidArgument("not read");
        {
          py::gil_scoped_release release;
          r = ingest::ReadRecording(path, o);
        }
        report.Rethrow();
        return std::make_shared<HeldRecording>(HeldRecording{Take(std::move(r)), o.timestamps});
      },
      py::arg("path"), py::arg("format"), py::arg("mapping"), py::arg("on_malformed"),
      py::arg("min_confidence"), py::arg("closed_openness"), py::arg("screen"), py::arg("companions"),
      py::arg("non_monotonic"), py::arg("duplicates"), py::arg("clock_jumps"), py::arg("progress"));

  m.def(
      "formats",
      [] {
        py::dict d;
        for (const ingest::FormatInfo& f : ingest::ListFormats()) d[py::str(f.name)] = f.description;
        return d;
      },
      "The readers regard has, by name, with what each reads (in detection order).");
  m.def(
      "detect_format", [](const std::filesystem::path& path) { return Take(ingest::DetectFormat(path)); },
      py::arg("path"), "The reader that matches the file's first bytes.");
}

}  // namespace regard::python
