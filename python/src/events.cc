// regard.detect(), regard.agreement() and the events' columns: C++ ViewingEvents to the columns of
// events.tsv (core/events_tsv.h: the same names, values and order) and back.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>

#include "bindings.h"
#include "events_columns.h"
#include "regard/core/events_tsv.h"
#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"

namespace regard::python {
namespace {

namespace fx = regard::fixations;

enum class Kind { kDouble, kInt, kText };

// One events.tsv column: how to read it off an event and how to set it (null for onset and
// duration, which start_ns and duration_ns hold exactly).
struct EventColumn {
  std::string name;
  Kind kind = Kind::kDouble;
  std::function<double(const ViewingEvent&, Timestamp start)> number{};
  std::function<std::string(const ViewingEvent&)> text{};
  std::function<void(ViewingEvent&, double)> set_number{};
  std::function<Status(ViewingEvent&, const std::string&)> set_text{};
  std::function<std::int64_t&(ViewingEvent&)> slot{};  // kInt: the value, read and written as int64
  bool required = false;                               // kText: a row may not leave it empty
};

// The 45 columns, in events.tsv's order.
const std::vector<EventColumn>& Table() {
  static const std::vector<EventColumn> table = [] {
    std::vector<EventColumn> t;
    auto num = [&](const std::string& name, std::function<double(const ViewingEvent&)> get,
                   std::function<void(ViewingEvent&, double)> set) {
      t.push_back({.name = name,
                   .kind = Kind::kDouble,
                   .number = [get](const ViewingEvent& e, Timestamp) { return get(e); },
                   .set_number = std::move(set)});
    };
    auto vec3 = [&](const std::string& prefix, std::function<Vec3d&(ViewingEvent&)> ref) {
      for (int k = 0; k < 3; ++k) {
        num(
            prefix + "xyz"[k],
            [ref, k](const ViewingEvent& e) { return ref(const_cast<ViewingEvent&>(e))[k]; },
            [ref, k](ViewingEvent& e, double v) { ref(e)[k] = v; });
      }
    };
    auto text = [&](const char* name, std::function<std::string(const ViewingEvent&)> get,
                    std::function<Status(ViewingEvent&, const std::string&)> set, bool required = false) {
      t.push_back({.name = name,
                   .kind = Kind::kText,
                   .text = std::move(get),
                   .set_text = std::move(set),
                   .required = required});
    };
    auto integer = [&](const char* name, std::function<std::int64_t&(ViewingEvent&)> slot) {
      t.push_back({.name = name, .kind = Kind::kInt, .slot = std::move(slot)});
    };
    // onset and duration are written only: start_ns and duration_ns hold them exactly.
    t.push_back({.name = "onset", .kind = Kind::kDouble, .number = [](const ViewingEvent& e, Timestamp s) {
                   return ToSeconds(e.start - s);
                 }});
    t.push_back({.name = "duration", .kind = Kind::kDouble, .number = [](const ViewingEvent& e, Timestamp) {
                   return ToSeconds(e.duration);
                 }});
    text(
        "trial_type", [](const ViewingEvent& e) { return std::string(ToString(e.type)); },
        [](ViewingEvent& e, const std::string& v) {
          for (int k = 0; k < kNumEventKinds; ++k)
            if (v == ToString(static_cast<EventKind>(k))) {
              e.type = static_cast<EventKind>(k);
              return OkStatus();
            }
          return InvalidArgument("expected fixation, saccade, pso, pursuit or blink, got '" + v + "'");
        },
        /*required=*/true);
    integer("first_sample", [](ViewingEvent& e) -> std::int64_t& { return e.first_sample; });
    integer("last_sample", [](ViewingEvent& e) -> std::int64_t& { return e.last_sample; });
    integer("start_ns", [](ViewingEvent& e) -> std::int64_t& { return e.start; });
    integer("duration_ns", [](ViewingEvent& e) -> std::int64_t& { return e.duration; });
    text(
        "frame", [](const ViewingEvent& e) { return std::string(ToString(e.frame)); },
        [](ViewingEvent& e, const std::string& v) {
          if (v != "head" && v != "world") return InvalidArgument("expected head or world, got '" + v + "'");
          e.frame = v == "head" ? GazeFrame::kHead : GazeFrame::kWorld;
          return OkStatus();
        },
        /*required=*/true);
    vec3("direction_", [](ViewingEvent& e) -> Vec3d& { return e.direction; });
    num(
        "dispersion_deg", [](const ViewingEvent& e) { return e.dispersion_deg; },
        [](ViewingEvent& e, double v) { e.dispersion_deg = v; });
    for (int k = 0; k < 3; ++k)
      num(
          k == 0   ? "por_x"
          : k == 1 ? "por_y"
                   : "por_z",
          [k](const ViewingEvent& e) { return e.point_of_regard ? (*e.point_of_regard)[k] : kNaN; },
          [k](ViewingEvent& e, double v) {
            if (!e.point_of_regard) e.point_of_regard = Vec3d(kNaN);
            (*e.point_of_regard)[k] = v;
          });
    text(
        "object", [](const ViewingEvent& e) { return e.object; },
        [](ViewingEvent& e, const std::string& v) {
          e.object = v;
          return OkStatus();
        });
    vec3("left_origin_", [](ViewingEvent& e) -> Vec3d& { return e.eye_origin[0]; });
    vec3("left_direction_", [](ViewingEvent& e) -> Vec3d& { return e.eye_direction[0]; });
    vec3("right_origin_", [](ViewingEvent& e) -> Vec3d& { return e.eye_origin[1]; });
    vec3("right_direction_", [](ViewingEvent& e) -> Vec3d& { return e.eye_direction[1]; });
    // head_tx .. head_qz: world_from_head, NaN where the event has none.
    auto pose = [](ViewingEvent& e) -> Rigid3d& {
      if (!e.world_from_head) e.world_from_head = Rigid3d{Quatd(kNaN, kNaN, kNaN, kNaN), Vec3d(kNaN)};
      return *e.world_from_head;
    };
    const char* pose_names[7] = {"head_tx", "head_ty", "head_tz", "head_qw", "head_qx", "head_qy", "head_qz"};
    for (int k = 0; k < 7; ++k)
      num(
          pose_names[k],
          [k](const ViewingEvent& e) {
            if (!e.world_from_head) return kNaN;
            const Rigid3d& p = *e.world_from_head;
            const double v[7] = {p.translation.x, p.translation.y, p.translation.z, p.rotation.w,
                                 p.rotation.x,    p.rotation.y,    p.rotation.z};
            return v[k];
          },
          [k, pose](ViewingEvent& e, double v) {
            Rigid3d& p = pose(e);
            double* slots[7] = {&p.translation.x, &p.translation.y, &p.translation.z, &p.rotation.w,
                                &p.rotation.x,    &p.rotation.y,    &p.rotation.z};
            *slots[k] = v;
          });
    num(
        "uv_u", [](const ViewingEvent& e) { return e.uv.x; }, [](ViewingEvent& e, double v) { e.uv.x = v; });
    num(
        "uv_v", [](const ViewingEvent& e) { return e.uv.y; }, [](ViewingEvent& e, double v) { e.uv.y = v; });
    vec3("local_", [](ViewingEvent& e) -> Vec3d& { return e.local_point; });
    num(
        "depth_m", [](const ViewingEvent& e) { return e.depth_m; },
        [](ViewingEvent& e, double v) { e.depth_m = v; });
    num(
        "depth_sigma_m", [](const ViewingEvent& e) { return e.depth_sigma_m; },
        [](ViewingEvent& e, double v) { e.depth_sigma_m = v; });
    text(
        "por_status", [](const ViewingEvent& e) { return std::string(ToString(e.por_status)); },
        [](ViewingEvent& e, const std::string& v) {
          if (!ParsePorStatus(v, &e.por_status))
            return InvalidArgument("expected one of " + PorStatusNames() + ", got '" + v + "'");
          return OkStatus();
        });
    text(
        "trial", [](const ViewingEvent& e) { return e.trial; },
        [](ViewingEvent& e, const std::string& v) {
          e.trial = v;
          return OkStatus();
        });
    text(
        "condition", [](const ViewingEvent& e) { return e.condition; },
        [](ViewingEvent& e, const std::string& v) {
          e.condition = v;
          return OkStatus();
        });
    return t;
  }();
  return table;
}

// A text cell from Python: None, NaN (pandas' missing value) and "" are all "no value".
bool TextOf(py::handle cell, std::string* out) {
  if (cell.is_none()) return false;
  if (py::isinstance<py::float_>(cell) && std::isnan(cell.cast<double>())) return false;
  *out = py::str(cell).cast<std::string>();
  return !out->empty();
}

}  // namespace

py::dict EventsToColumns(const std::vector<ViewingEvent>& events, Timestamp recording_start) {
  py::dict out;
  for (const EventColumn& c : Table()) {
    if (c.kind == Kind::kText) {
      py::list cells(events.size());
      for (std::size_t i = 0; i < events.size(); ++i) {
        const std::string s = c.text(events[i]);
        cells[i] = s.empty() ? py::object(py::none()) : py::object(py::str(s));
      }
      out[py::str(c.name)] = cells;
    } else if (c.kind == Kind::kInt) {
      std::vector<std::int64_t> v(events.size());
      for (std::size_t i = 0; i < events.size(); ++i) v[i] = c.slot(const_cast<ViewingEvent&>(events[i]));
      out[py::str(c.name)] = Owned(std::move(v));
    } else {
      std::vector<double> v(events.size());
      for (std::size_t i = 0; i < events.size(); ++i) v[i] = c.number(events[i], recording_start);
      out[py::str(c.name)] = Owned(std::move(v));
    }
  }
  return out;
}

std::vector<ViewingEvent> ColumnsToEvents(const py::dict& columns, const std::string& what) {
  auto missing = [&](const std::string& name) { return !columns.contains(py::str(name)); };
  for (const char* required : {"trial_type", "first_sample", "last_sample", "start_ns", "duration_ns"})
    if (missing(required))
      Throw(InvalidArgument(what + ": no column '" + required +
                            "' (events as regard.detect() or regard.read_events() give them)"));
  const std::size_t n = py::len(columns["trial_type"]);
  std::vector<ViewingEvent> events(n);
  for (const EventColumn& c : Table()) {
    if (missing(c.name) || (c.kind == Kind::kDouble && !c.set_number)) continue;
    py::object cells = columns[py::str(c.name)];
    if (py::len(cells) != n)
      Throw(InvalidArgument(what + ": column '" + c.name + "' has " + std::to_string(py::len(cells)) +
                            " rows, trial_type " + std::to_string(n)));
    if (c.kind == Kind::kText) {
      py::sequence seq = cells;
      std::string s;
      for (std::size_t i = 0; i < n; ++i) {
        if (!TextOf(seq[i], &s)) s.clear();
        if (s.empty() && c.required)
          Throw(InvalidArgument(what + ": row " + std::to_string(i) + ": column '" + c.name + "' is empty"));
        if (s.empty()) continue;
        if (Status st = c.set_text(events[i], s); !st.ok())
          Throw(InvalidArgument(what + ": row " + std::to_string(i) + ": column '" + c.name +
                                "': " + st.message()));
      }
    } else if (c.kind == Kind::kInt) {
      auto a = py::array_t<std::int64_t, py::array::forcecast>::ensure(cells);
      if (!a) Throw(InvalidArgument(what + ": column '" + c.name + "': expected integers"));
      auto v = a.unchecked<1>();
      for (std::size_t i = 0; i < n; ++i) c.slot(events[i]) = v(static_cast<py::ssize_t>(i));
    } else {
      auto a = py::array_t<double, py::array::forcecast>::ensure(cells);
      if (!a) Throw(InvalidArgument(what + ": column '" + c.name + "': expected numbers"));
      auto v = a.unchecked<1>();
      for (std::size_t i = 0; i < n; ++i) c.set_number(events[i], v(static_cast<py::ssize_t>(i)));
    }
  }
  // A point of regard or a head pose is there only where all its values are.
  for (ViewingEvent& e : events) {
    if (e.point_of_regard && !IsFinite(*e.point_of_regard)) e.point_of_regard.reset();
    if (e.world_from_head) {
      const Rigid3d& p = *e.world_from_head;
      if (!IsFinite(p.translation) || !std::isfinite(p.rotation.w) || !std::isfinite(p.rotation.x) ||
          !std::isfinite(p.rotation.y) || !std::isfinite(p.rotation.z))
        e.world_from_head.reset();
    }
  }
  return events;
}

namespace {

fx::DetectorConfig Config(const std::string& method, const std::string& preset,
                          const std::vector<std::string>& options, const std::string& frame,
                          const std::string& eyes, bool vendor_blinks) {
  fx::DetectorConfig c = Take(fx::MakeDetectorConfig(method, preset, options));
  if (frame == "head") {
    c.angles.frame = GazeFrame::kHead;
  } else if (frame == "world") {
    c.angles.frame = GazeFrame::kWorld;
  } else if (!frame.empty()) {
    Throw(
        InvalidArgument("frame: expected 'head' or 'world' (or None: world where the recording has head "
                        "poses), got '" +
                        frame + "'"));
  }
  if (eyes == "mean") {
    c.angles.eyes = fx::EyeChoice::kMean;
  } else if (eyes == "left") {
    c.angles.eyes = fx::EyeChoice::kLeft;
  } else if (eyes == "right") {
    c.angles.eyes = fx::EyeChoice::kRight;
  } else if (eyes == "combined") {
    c.angles.eyes = fx::EyeChoice::kCombined;
  } else {
    Throw(InvalidArgument("eyes: expected 'mean', 'left', 'right' or 'combined', got '" + eyes + "'"));
  }
  c.angles.vendor_blinks = vendor_blinks;
  return c;
}

fx::Detection Run(const Recording& rec, const fx::DetectorConfig& config) {
  Result<fx::Detection> d = InvalidArgument("not detected");
  {
    py::gil_scoped_release release;
    d = fx::Detect(rec, config);
  }
  return Take(std::move(d));
}

Timestamp StartOf(const Recording& rec) { return rec.samples.empty() ? 0 : rec.samples.time().front(); }

}  // namespace

void BindEvents(py::module_& m) {
  py::list classes;
  for (int i = 0; i < fx::kNumSampleClasses; ++i)
    classes.append(fx::ToString(static_cast<fx::SampleClass>(i)));
  m.attr("CLASS_NAMES") = py::tuple(classes);

  m.def(
      "_detect",
      [](const std::shared_ptr<HeldRecording>& held, const std::string& method, const std::string& preset,
         const std::vector<std::string>& options, const std::string& frame, const std::string& eyes,
         bool vendor_blinks) {
        const Recording* rec = &held->recording;
        const fx::DetectorConfig config = Config(method, preset, options, frame, eyes, vendor_blinks);
        fx::Detection d = Run(*rec, config);
        py::dict info;
        info["method"] = config.method;
        info["preset"] = config.preset;
        py::dict values;
        for (const auto& [key, value] : fx::OptionValues(config)) values[py::str(key)] = value;
        info["options"] = values;
        info["warnings"] = d.warnings;
        info["recording_start_ns"] = StartOf(*rec);
        info["source_file"] = rec->info.source_file;
        std::vector<std::uint8_t> labels(d.labels.size());
        for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint8_t>(d.labels[i]);
        return py::make_tuple(EventsToColumns(d.events, StartOf(*rec)), Owned(std::move(labels)), info);
      },
      py::arg("recording"), py::arg("method"), py::arg("preset"), py::arg("options"), py::arg("frame"),
      py::arg("eyes"), py::arg("vendor_blinks"));

  m.def(
      "_agreement",
      [](const std::shared_ptr<HeldRecording>& held, const std::string& method, const std::string& preset,
         const std::vector<std::string>& options, const std::string& frame, const std::string& eyes,
         bool vendor_blinks, const std::string& labels, bool vendor, py::object reference_events) {
        if (int(!labels.empty()) + int(vendor) + int(!reference_events.is_none()) != 1)
          Throw(InvalidArgument("give one reference: labels=COLUMN, vendor=True or events=DATAFRAME"));
        const Recording* rec = &held->recording;
        const fx::DetectorConfig config = Config(method, preset, options, frame, eyes, vendor_blinks);
        const fx::Detection d = Run(*rec, config);
        const fx::AgreementReference ref =
            !labels.empty() ? Take(fx::LabelReference(*rec, labels))
            : vendor        ? fx::VendorReference(*rec)
                            : Take(fx::EventsReference(
                                  *rec, ColumnsToEvents(reference_events.cast<py::dict>(), "events"), "events"));
        py::list rows;
        for (const fx::ClassAgreement& a : fx::Agree(ref, d))
          rows.append(
              py::dict(py::arg("class") = fx::ToString(a.cls), py::arg("kappa") = a.kappa,
                       py::arg("reference_samples") = a.reference_samples,
                       py::arg("reference_samples_agreeing") = a.reference_samples_agreeing,
                       py::arg("reference_events") = a.events.reference,
                       py::arg("detected_events") = a.events.detected, py::arg("matched") = a.events.matched,
                       py::arg("precision") = a.events.precision, py::arg("recall") = a.events.recall,
                       py::arg("f1") = a.events.f1, py::arg("onset_rms_samples") = a.events.onset_rms_samples,
                       py::arg("offset_rms_samples") = a.events.offset_rms_samples));
        return rows;
      },
      py::arg("recording"), py::arg("method"), py::arg("preset"), py::arg("options"), py::arg("frame"),
      py::arg("eyes"), py::arg("vendor_blinks"), py::arg("labels"), py::arg("vendor"), py::arg("events"));

  m.def(
      "_read_events",
      [](const std::string& path) {
        const std::vector<ViewingEvent> events = Take(ReadEventsTsv(path));
        // onset counts from the recording's first sample, which only the onsets tell: the first
        // event's start less its onset (written to the nanosecond's precision).
        Timestamp start = 0;
        if (!events.empty()) {
          std::ifstream f(path);
          std::string header, row;
          std::getline(f, header);
          std::getline(f, row);
          const double onset = std::strtod(row.c_str(), nullptr);
          start = events.front().start - static_cast<Timestamp>(std::llround(onset * 1e9));
        }
        return py::make_tuple(EventsToColumns(events, start), start);
      },
      py::arg("path"));
  m.def(
      "_write_events",
      [](const py::dict& columns, Timestamp recording_start, const std::string& path) {
        const std::vector<ViewingEvent> events = ColumnsToEvents(columns, path);
        ThrowIfError(WriteEventsTsv(events, recording_start, path));
      },
      py::arg("columns"), py::arg("recording_start_ns"), py::arg("path"));

  py::list presets;
  for (const fx::Preset& p : fx::Presets()) presets.append(py::make_tuple(p.name, p.source, p.config.method));
  m.attr("_PRESETS") = presets;
}

}  // namespace regard::python
