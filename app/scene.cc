// regard scene: what a researcher checks in a scene before a study — nodes, meshes, triangles,
// bounds in metres, animations, targets, and the UV check of each target.
#include "regard/scene/scene.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "regard/scene/registration.h"
#include "regard/scene/state.h"
#include "regard/scene/targets.h"

namespace regard::app {
namespace {

using nlohmann::json;

struct Bounds {
  Vec3d lo{std::numeric_limits<double>::infinity()}, hi{-std::numeric_limits<double>::infinity()};
  void Add(const Vec3d& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
  bool empty() const { return !(lo.x <= hi.x); }
};

Bounds WorldBounds(const scene::Scene& s) {
  const scene::SceneState st = scene::RestState(s);
  Bounds b;
  std::vector<Vec3f> world;
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    if (s.nodes[i].mesh < 0) continue;
    scene::WorldPositions(s, st, static_cast<int>(i), &world);
    for (const Vec3f& p : world) b.Add(Vec3d(p));
  }
  return b;
}

std::string Pct(double share) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f%%", 100 * share);
  return b;
}

}  // namespace

void AddScene(CLI::App& app) {
  struct Args {
    std::string file;
    std::vector<std::string> targets;
    scene::LoadOptions load;
    bool share_instances = false;
    int uv_set = 0;
    std::string uv_images;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "scene",
      "Check a glTF scene before a study: nodes, meshes, triangles, bounds, animations, targets, UVs");
  cmd->add_option("scene", args->file, "the scene (.gltf or .glb)")->required();
  cmd->add_option(
      "--targets", args->targets,
      "name patterns of the nodes that get Attention Textures ('*', '?'; repeatable; default: every "
      "node with UVs)");
  cmd->add_flag("--share-instances", args->share_instances, "nodes showing the same mesh share one texture");
  AddResourceFolders(cmd, &args->load);
  cmd->add_option("--uv-set", args->uv_set, "the UV set of the textures: 0 or 1")->check(CLI::Range(0, 1));
  cmd->add_option("--uv-images", args->uv_images,
                  "write each target's UV check image (layout grey, overlaps red) into this folder");
  cmd->add_flag("--json", args->json, "print the report as JSON");
  cmd->callback([args] {
    auto fail = [](const Status& s) { g_exit_code = Fail("scene", s); };
    Result<scene::Scene> s = scene::LoadScene(args->file, args->load);
    if (!s.ok()) return fail(s.status());
    scene::TargetOptions to;
    to.patterns = args->targets;
    to.share_instances = args->share_instances;
    to.uv_set = args->uv_set;
    Result<scene::TargetSet> targets = scene::SelectTargets(*s, to);
    if (!targets.ok()) return fail(targets.status());
    if (!args->uv_images.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(args->uv_images, ec);
      if (ec) return fail(IoError(args->uv_images + ": cannot create the folder: " + ec.message()));
    }
    scene::UvCheckOptions uo;
    uo.uv_set = args->uv_set;
    json jt = json::array();
    std::vector<std::string> lines;
    // The check depends on the mesh alone: once a mesh, however many nodes show it.
    std::map<int, std::pair<scene::UvReport, std::vector<std::uint8_t>>> checked;
    for (const scene::Target& t : targets->targets) {
      const scene::Mesh& m = s->meshes[static_cast<std::size_t>(t.mesh)];
      auto found = checked.find(t.mesh);
      if (found == checked.end()) {
        std::vector<std::uint8_t> image_rgb;
        const scene::UvReport report = scene::CheckUvs(m, uo, args->uv_images.empty() ? nullptr : &image_rgb);
        found = checked.emplace(t.mesh, std::make_pair(report, std::move(image_rgb))).first;
      }
      const scene::UvReport& r = found->second.first;
      const std::vector<std::uint8_t>& rgb = found->second.second;
      std::string image;
      if (!args->uv_images.empty()) {
        image = (std::filesystem::path(args->uv_images) / (FileName(t.name) + ".uv.png")).string();
        if (Status w = scene::WritePng(image, uo.resolution, uo.resolution, rgb); !w.ok()) return fail(w);
      }
      jt.push_back({{"name", t.name},
                    {"mesh", m.name},
                    {"nodes", t.nodes.size()},
                    {"triangles", m.triangle_count()},
                    {"surface_m2", r.surface_m2},
                    {"uv_overlap_share", r.overlap_share},
                    {"uv_outside_share", r.outside_share},
                    {"uv_degenerate_triangles", r.degenerate},
                    {"warning", r.warn},
                    {"uv_image", image}});
      char b[512];
      std::snprintf(b, sizeof b, "%-24s %7zu triangles  %8.3f m2  UV overlap %6s  outside %6s%s",
                    t.name.c_str(), m.triangle_count(), r.surface_m2, Pct(r.overlap_share).c_str(),
                    Pct(r.outside_share).c_str(),
                    r.warn ? "  WARNING: texels shared or outside [0,1]; attention there is ambiguous" : "");
      lines.push_back(b);
    }
    const Bounds b = WorldBounds(*s);
    std::size_t with_mesh = 0;
    for (const scene::Node& n : s->nodes) with_mesh += n.mesh >= 0;
    std::vector<std::string> warnings = s->warnings;
    warnings.insert(warnings.end(), targets->warnings.begin(), targets->warnings.end());
    if (args->json) {
      json anims = json::array();
      for (const scene::Animation& a : s->animations)
        anims.push_back({{"name", a.name}, {"channels", a.channels.size()}, {"duration_s", a.duration_s}});
      json out = {{"file", s->source_file},
                  {"nodes", s->nodes.size()},
                  {"nodes_with_mesh", with_mesh},
                  {"meshes", s->meshes.size()},
                  {"triangles", s->triangle_count()},
                  {"materials", s->materials.size()},
                  {"skins", s->skins.size()},
                  {"animations", anims},
                  {"targets", jt},
                  {"warnings", warnings}};
      if (!b.empty())
        out["bounds_m"] = {{"min", {b.lo.x, b.lo.y, b.lo.z}},
                           {"max", {b.hi.x, b.hi.y, b.hi.z}},
                           {"size", {b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z}}};
      std::cout << out.dump(2) << "\n";
      return;
    }
    std::printf("file        %s\n", s->source_file.c_str());
    std::printf("nodes       %zu (%zu with a mesh), %zu meshes, %zu materials, %zu skins\n", s->nodes.size(),
                with_mesh, s->meshes.size(), s->materials.size(), s->skins.size());
    std::printf("triangles   %zu (all instances)\n", s->triangle_count());
    if (!b.empty())
      std::printf("bounds      %.3f x %.3f x %.3f m, from (%.3f, %.3f, %.3f) to (%.3f, %.3f, %.3f)\n",
                  b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z, b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y,
                  b.hi.z);
    for (const scene::Animation& a : s->animations)
      std::printf("animation   %s: %zu channels, %.3f s\n", a.name.c_str(), a.channels.size(), a.duration_s);
    std::printf("targets     %zu\n", targets->targets.size());
    for (const std::string& l : lines) std::printf("  %s\n", l.c_str());
    for (const std::string& w : warnings) std::printf("warning     %s\n", w.c_str());
  });
}

void AddRegister(CLI::App& app) {
  struct Args {
    std::string points, out;
    scene::RegistrationOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "register", "Fit the transform from a tracker's frame into the scene's from points measured in both");
  cmd->add_option("POINTS", args->points, "CSV: name,tracker_x,tracker_y,tracker_z,world_x,world_y,world_z (metres)")
      ->required();
  cmd->add_option("--out", args->out, "the transform to write (JSON: --registration of gaze, calibrate, bake)");
  cmd->add_flag("--scale", args->options.fit_scale, "also fit a scale (a tracker in other units)");
  cmd->add_option("--huber-m", args->options.huber_m, "the robust loss's scale (metres)")->capture_default_str();
  cmd->callback([args] {
    auto fail = [](const Status& s) { g_exit_code = Fail("register", s); };
    auto points = scene::ReadPointPairs(args->points);
    if (!points.ok()) return fail(points.status());
    auto r = scene::FitRegistration(*points, args->options);
    if (!r.ok()) return fail(Status(r.status().code(), args->points + ": " + r.status().message()));
    std::printf("%s", r->BriefReport().c_str());
    if (!args->out.empty()) {
      if (Status w = scene::WriteRegistration(*r, args->out); !w.ok()) return fail(w);
      std::printf("wrote       %s\n", args->out.c_str());
    }
  });
}

}  // namespace regard::app
