// regard.Scene, regard.locate() and regard.bake(): a scene with its targets and ray caster, the
// points of regard of events in it, and the events baked into Attention Textures, with the files
// `regard bake` writes.
#include "regard/scene/scene.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>

#include "bindings.h"
#include "events_columns.h"
#include "regard/core/hash.h"
#include "regard/gaze/por.h"
#include "regard/heatmap/bake.h"
#include "regard/heatmap/export.h"
#include "regard/scene/poses.h"
#include "regard/scene/raycast.h"
#include "regard/scene/targets.h"
#include "regard/scene/write.h"

namespace regard::python {
namespace {

// A loaded scene, its targets (patterns as given), and its ray caster.
struct LoadedScene {
  std::string path;
  std::vector<std::string> patterns;
  scene::Scene scene;
  scene::TargetSet targets;
  std::optional<scene::RayCaster> caster;
  // The ray caster follows the scene's motion from call to call: one locate() or bake() at a time
  // on a scene (other Python threads may call them while the GIL is released).
  std::mutex busy;
};
using ScenePtr = std::shared_ptr<LoadedScene>;

ScenePtr Load(const std::filesystem::path& file, const std::vector<std::string>& patterns,
              bool share_instances, const std::vector<std::filesystem::path>& folders) {
  auto s = std::make_shared<LoadedScene>();
  const std::string path = file.string();
  std::vector<std::string> resource_folders;
  for (const auto& f : folders) resource_folders.push_back(f.string());
  s->path = path;
  s->patterns = patterns;
  Status failed;
  {
    py::gil_scoped_release release;
    scene::LoadOptions load;
    load.resource_folders = resource_folders;
    Result<scene::Scene> loaded = scene::LoadScene(path, load);
    if (!loaded.ok()) {
      failed = loaded.status();
    } else {
      s->scene = std::move(*loaded);
      scene::TargetOptions to;
      to.patterns = patterns;
      to.share_instances = share_instances;
      Result<scene::TargetSet> targets = scene::SelectTargets(s->scene, to);
      if (!targets.ok()) {
        failed = targets.status();
      } else {
        s->targets = std::move(*targets);
        Result<scene::RayCaster> caster = scene::RayCaster::Create(s->scene);
        if (caster.ok()) {
          s->caster = std::move(*caster);
        } else {
          failed = caster.status();
        }
      }
    }
  }
  ThrowIfError(failed);
  return s;
}

// How the scene moves during these events: its animations from the first event on (plus
// animation_start_s), looped or not, and the tracked poses of `object_poses` (a pose file).
scene::Motion MotionOf(const LoadedScene& s, const std::vector<std::vector<ViewingEvent>>& viewers,
                       double animation_start_s, bool loop, const std::string& object_poses) {
  scene::Motion motion;
  Timestamp first = std::numeric_limits<Timestamp>::max();
  for (const auto& v : viewers)
    if (!v.empty()) first = std::min(first, v.front().start);
  motion.animation_start =
      (first == std::numeric_limits<Timestamp>::max() ? 0 : first) + FromSeconds(animation_start_s);
  motion.loop = loop;
  if (!object_poses.empty()) motion.tracks = Take(scene::ReadNodeTracks(s.scene, object_poses));
  return motion;
}

bool Moves(const LoadedScene& s, const scene::Motion& m) {
  return !s.scene.animations.empty() || !m.tracks.empty();
}

// A bake: its scene, baker (for the coverage masks its files are dilated with), the summed set and
// each viewer's, and what the EXRs' metadata records.
struct Baked {
  ScenePtr scene;
  scene::Motion motion;
  std::unique_ptr<heatmap::Baker> baker;
  heatmap::AttentionSet sum;
  std::vector<std::string> viewer_names;
  std::vector<heatmap::AttentionSet> viewers;
  heatmap::BakeStats stats;
  std::map<std::string, std::string> metadata;
  int uv_set = 0;
};
using BakedPtr = std::shared_ptr<Baked>;

py::dict Textures(const heatmap::AttentionSet& set) {
  py::dict out;
  for (std::size_t i = 0; i < set.textures.size(); ++i) {
    // Row-major, row 0 at v = 0 (as ReadAttentionExr gives it): values[y * r + x].
    const auto r = static_cast<std::size_t>(set.textures[i].resolution());
    out[py::str(set.names[i])] = Owned(set.textures[i].ToFloat(), r);
  }
  return out;
}

heatmap::ColorOptions Colors(const std::string& colormap, const std::string& scale, double percentile,
                             double absolute_s, int dilate_texels) {
  heatmap::ColorOptions c;
  c.colormap = colormap;
  if (!heatmap::ParseScale(scale, &c.scale))
    Throw(InvalidArgument("scale: expected 'max', 'percentile' or 'absolute', got '" + scale + "'"));
  c.percentile = percentile;
  c.absolute_s = absolute_s;
  c.dilate_texels = dilate_texels;
  if (std::string e = c.Check(); !e.empty()) Throw(InvalidArgument(e));
  return c;
}

// The set's EXRs and PNGs in `dir` (and the emissive layers with `emissive`), as `regard bake`
// writes them; returns the indices of the targets written.
std::vector<std::size_t> Write(const Baked& b, const heatmap::AttentionSet& set, const std::string& dir,
                               const heatmap::ColorOptions& color, bool emissive,
                               const std::string& viewers) {
  heatmap::SetWriteOptions wo;
  wo.color = color;
  wo.emissive = emissive;
  wo.metadata = b.metadata;
  wo.metadata["viewers"] = viewers;
  Result<std::vector<std::size_t>> written = InvalidArgument("not written");
  {
    py::gil_scoped_release release;
    written = heatmap::WriteBakedSet(*b.baker, set, dir, wo);
  }
  return Take(std::move(written));
}

std::string Joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

}  // namespace

void BindScene(py::module_& m) {
  py::class_<LoadedScene, ScenePtr>(m, "Scene",
                                    "A glTF scene (.gltf or .glb), its targets and its ray caster.\n\n"
                                    "targets: shell-style patterns on node names; none: every node with UVs.")
      .def(py::init(&Load), py::arg("path"), py::arg("targets") = std::vector<std::string>{},
           py::arg("share_instances") = false,
           py::arg("resource_folders") = std::vector<std::filesystem::path>{})
      .def_property_readonly("path", [](const LoadedScene& s) { return s.path; })
      .def_property_readonly(
          "targets",
          [](const LoadedScene& s) {
            std::vector<std::string> names;
            for (const scene::Target& t : s.targets.targets) names.push_back(t.name);
            return names;
          },
          "The target names, in the order textures are baked.")
      .def_property_readonly("nodes",
                             [](const LoadedScene& s) {
                               std::vector<std::string> names;
                               for (const scene::Node& n : s.scene.nodes) names.push_back(n.name);
                               return names;
                             })
      .def_property_readonly("warnings",
                             [](const LoadedScene& s) {
                               std::vector<std::string> w = s.scene.warnings;
                               w.insert(w.end(), s.targets.warnings.begin(), s.targets.warnings.end());
                               return w;
                             })
      .def("__repr__", [](const LoadedScene& s) {
        return "<regard.Scene " + s.path + ": " + std::to_string(s.scene.nodes.size()) + " nodes, " +
               std::to_string(s.targets.targets.size()) + " targets>";
      });

  m.def(
      "_locate",
      [](const py::dict& columns, const ScenePtr& s, const std::string& method, const std::string& eye,
         double cone_deg, double max_depth_m, double precision_deg, bool head_fixed, double animation_start_s,
         bool loop, const std::string& object_poses, Timestamp recording_start) {
        gaze::PorOptions po;
        if (!gaze::ParsePorMethod(method, &po.method))
          Throw(InvalidArgument("method: expected 'raycast', 'vergence' or 'hybrid', got '" + method + "'"));
        if (!gaze::ParseRayEye(eye, &po.eye))
          Throw(InvalidArgument("eye: expected 'cyclopean', 'left' or 'right', got '" + eye + "'"));
        po.vergence.max_depth_m = max_depth_m;
        po.vergence.precision_deg = precision_deg;
        po.use_cone = cone_deg > 0;
        po.cone.tolerance_deg = cone_deg;
        if (std::string e = po.Check(); !e.empty()) Throw(InvalidArgument(e));
        if (po.method != gaze::PorMethod::kVergence && !s)
          Throw(InvalidArgument("method '" + method + "' needs a scene"));
        std::vector<ViewingEvent> events = ColumnsToEvents(columns, "events");
        if (head_fixed)
          for (ViewingEvent& e : events) e.world_from_head = Rigid3d{};
        gaze::SceneView view;
        scene::Motion motion;
        if (s) {
          motion = MotionOf(*s, {events}, animation_start_s, loop, object_poses);
          view.scene = &s->scene;
          view.caster = &*s->caster;
          view.motion = Moves(*s, motion) ? &motion : nullptr;
          if (!s->patterns.empty())
            for (int t : s->targets.target_of_node) view.accept.push_back(t >= 0);
        }
        gaze::PorSummary sum;
        {
          py::gil_scoped_release release;
          std::unique_lock<std::mutex> lock;
          if (s) lock = std::unique_lock<std::mutex>(s->busy);
          sum = gaze::LocateEvents(&events, s ? &view : nullptr, po);
        }
        py::dict summary(py::arg("total") = sum.events, py::arg("located") = sum.located,
                         py::arg("on_object") = sum.on_object, py::arg("no_head_pose") = sum.no_head_pose,
                         py::arg("no_hit") = sum.no_hit, py::arg("back_face") = sum.back_face,
                         py::arg("depth_flagged") = sum.depth_flagged);
        return py::make_tuple(EventsToColumns(events, recording_start), summary);
      },
      py::arg("events"), py::arg("scene"), py::arg("method"), py::arg("eye"), py::arg("cone_deg"),
      py::arg("max_depth_m"), py::arg("precision_deg"), py::arg("head_fixed"), py::arg("animation_start_s"),
      py::arg("loop"), py::arg("object_poses"), py::arg("recording_start_ns"));

  py::class_<Baked, BakedPtr>(m, "_Baked")
      .def("textures", [](const Baked& b) { return Textures(b.sum); })
      .def(
          "viewer_textures", [](const Baked& b, std::size_t i) { return Textures(b.viewers.at(i)); },
          py::arg("viewer"))
      .def_property_readonly("viewer_names", [](const Baked& b) { return b.viewer_names; })
      .def_property_readonly("stats",
                             [](const Baked& b) {
                               return py::dict(py::arg("events") = b.stats.events,
                                               py::arg("painted") = b.stats.baked,
                                               py::arg("texel_updates") = b.stats.texel_updates,
                                               py::arg("visibility_rays") = b.stats.visibility_rays,
                                               py::arg("shadow_maps") = b.stats.shadow_maps);
                             })
      .def_property_readonly("backend", [](const Baked& b) { return b.baker->backend(); })
      .def_property_readonly("warnings", [](const Baked& b) { return b.baker->warnings(); })
      .def_property_readonly("metadata", [](const Baked& b) { return b.metadata; })
      .def(
          "write",
          [](const Baked& b, const std::string& dir, int viewer, const std::string& colormap,
             const std::string& scale, double percentile, double absolute_s, int dilate_texels,
             bool emissive) {
            const heatmap::ColorOptions color =
                Colors(colormap, scale, percentile, absolute_s, dilate_texels);
            const heatmap::AttentionSet& set =
                viewer < 0 ? b.sum : b.viewers.at(static_cast<std::size_t>(viewer));
            const std::string who =
                viewer < 0 ? Joined(b.viewer_names) : b.viewer_names.at(static_cast<std::size_t>(viewer));
            return Write(b, set, dir, color, emissive, who);
          },
          py::arg("dir"), py::arg("viewer"), py::arg("colormap"), py::arg("scale"), py::arg("percentile"),
          py::arg("absolute_s"), py::arg("dilate_texels"), py::arg("emissive"))
      .def(
          "write_glb",
          [](const Baked& b, const std::string& dir, const std::vector<std::size_t>& written,
             const std::string& path) {
            Status failed;
            {
              py::gil_scoped_release release;
              Result<std::vector<scene::TextureOverlay>> overlays = heatmap::ReadOverlays(
                  b.scene->targets, written, dir, ".emissive.png", "attention ", b.uv_set);
              failed = overlays.ok() ? scene::WriteSceneWithOverlays(b.scene->scene, *overlays, path)
                                     : overlays.status();
            }
            ThrowIfError(failed);
          },
          py::arg("dir"), py::arg("written"), py::arg("path"));

  m.def(
      "_bake",
      [](const ScenePtr& s, const std::vector<py::dict>& viewer_columns,
         const std::vector<std::string>& names, int resolution, double near_m, int max_resolution,
         const std::string& kernel, double theta_deg, double cutoff_sigmas, const std::string& visibility,
         const std::string& backend, int jobs, double animation_start_s, bool loop,
         const std::string& object_poses, py::object progress) {
        heatmap::BakeOptions o;
        o.resolution = resolution;
        o.near_m = near_m;
        o.max_resolution = max_resolution;
        if (!heatmap::ParseKernel(kernel, &o.model.kernel))
          Throw(InvalidArgument("kernel: expected 'gaussian' or 'cone', got '" + kernel + "'"));
        o.model.theta_deg = theta_deg;
        o.model.cutoff_sigmas = cutoff_sigmas;
        if (!heatmap::ParseVisibility(visibility, &o.visibility))
          Throw(InvalidArgument("visibility: expected 'exact', 'shadowmap' or 'none', got '" + visibility +
                                "'"));
        o.jobs = jobs;
        if (std::string e = o.Check(); !e.empty()) Throw(InvalidArgument(e));
        heatmap::Backend be = heatmap::Backend::kCpu;
        if (!heatmap::ParseBackend(backend, &be))
          Throw(InvalidArgument("backend: expected 'cpu' or 'gl', got '" + backend + "'"));
        if (s->targets.targets.empty()) Throw(InvalidArgument(s->path + ": no target has UVs to bake into"));

        auto b = std::make_shared<Baked>();
        b->scene = s;
        b->viewer_names = names;
        b->uv_set = o.uv_set;
        std::vector<std::vector<ViewingEvent>> viewers;
        std::size_t total = 0;
        for (std::size_t v = 0; v < viewer_columns.size(); ++v) {
          viewers.push_back(ColumnsToEvents(viewer_columns[v], "events of " + names.at(v)));
          if (std::none_of(viewers.back().begin(), viewers.back().end(),
                           [](const ViewingEvent& e) { return e.point_of_regard.has_value(); }))
            Throw(InvalidArgument("events of " + names[v] +
                                  ": no event has a point of regard (regard.locate() places them)"));
          total += viewers.back().size();
        }
        b->motion = MotionOf(*s, viewers, animation_start_s, loop, object_poses);
        Progress report(std::move(progress));
        Status failed;
        {
          py::gil_scoped_release release;
          const std::lock_guard<std::mutex> lock(s->busy);
          auto made = heatmap::MakeBaker(be, s->scene, s->targets, &*s->caster,
                                         Moves(*s, b->motion) ? &b->motion : nullptr, o);
          if (!made.ok()) {
            failed = made.status();
          } else {
            b->baker = std::move(*made);
            if (report.active())
              b->baker->SetProgress([&report, total](std::size_t events) {
                report.Add("baking", static_cast<double>(events), static_cast<double>(total));
              });
            b->viewers.resize(viewers.size());
            for (std::size_t v = 0; v < viewers.size(); ++v) {
              b->stats += b->baker->Bake(viewers[v], &b->viewers[v]);
              b->sum += b->viewers[v];
            }
            b->baker->SetProgress(nullptr);
          }
        }
        report.Rethrow();
        ThrowIfError(failed);
        const std::string settings = heatmap::SettingsText(o, be);
        b->metadata = {{"units", "seconds of attention per texel"},
                       {"kernel", kernel},
                       {"theta_deg", std::to_string(o.model.theta_deg)},
                       {"cutoff_sigmas", std::to_string(o.model.cutoff_sigmas)},
                       {"visibility", visibility},
                       {"settings", settings},
                       {"scene", s->path},
                       {"version", REGARD_VERSION}};
        return b;
      },
      py::arg("scene"), py::arg("viewers"), py::arg("names"), py::arg("resolution"), py::arg("near_m"),
      py::arg("max_resolution"), py::arg("kernel"), py::arg("theta_deg"), py::arg("cutoff_sigmas"),
      py::arg("visibility"), py::arg("backend"), py::arg("jobs"), py::arg("animation_start_s"),
      py::arg("loop"), py::arg("object_poses"), py::arg("progress"));

  m.def(
      "read_exr",
      [](const std::filesystem::path& path) {
        heatmap::ExrAttention e = Take(heatmap::ReadAttentionExr(path.string()));
        const auto r = static_cast<std::size_t>(e.resolution);
        return py::make_tuple(Owned(std::move(e.values), r), e.metadata);
      },
      py::arg("path"),
      "An Attention Texture's EXR (as regard bake writes it): (values, metadata), values[v, u] in seconds "
      "of attention per texel, row 0 at v = 0; metadata: the file's regard: attributes.");
}

}  // namespace regard::python
