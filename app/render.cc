// regard render: pictures of the heat-mapped scene (reviewer renders) from the textures `regard
// bake` wrote — from given cameras, or from cameras chosen to frame the attended part of the scene
// and its most attended targets.
#include "regard/heatmap/render.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "commands.h"
#include "progress.h"
#include "regard/core/files.h"
#include "regard/heatmap/export.h"

namespace regard::app {
namespace {

// "ex,ey,ez,tx,ty,tz[,fov]" (metres, degrees).
Result<heatmap::Camera> ParseCamera(const std::string& text, int index) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      return InvalidArgument("--camera '" + text + "': '" + part + "' is not a number");
    }
  }
  if (v.size() != 6 && v.size() != 7)
    return InvalidArgument("--camera '" + text +
                           "': expected ex,ey,ez,tx,ty,tz[,fov_deg] (6 or 7 numbers), got " +
                           std::to_string(v.size()));
  heatmap::Camera c;
  c.name = "camera_" + std::to_string(index + 1);
  c.eye = Vec3d(v[0], v[1], v[2]), c.look_at = Vec3d(v[3], v[4], v[5]);
  if (v.size() == 7) c.fov_y_deg = v[6];
  return c;
}

}  // namespace

void AddRender(CLI::App& app) {
  struct Args {
    std::string scene, attention, out, scale = "max";
    std::vector<std::string> targets, cameras;
    scene::LoadOptions load;
    std::string scene_colors = "grey";
    bool share_instances = false, plain = false, no_color_bar = false;
    int per_target = 3;
    heatmap::RenderOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Pictures of the heat-mapped scene (Phong shading, heat map over the materials) as PNG");
  cmd->add_option("--scene", args->scene, "the scene (.gltf/.glb) the textures were baked on")->required();
  cmd->add_option("--attention", args->attention, "the folder of <target>.exr that regard bake wrote")
      ->required();
  cmd->add_option("--targets", args->targets, "name patterns of the target nodes, as given to regard bake");
  AddResourceFolders(cmd, &args->load);
  cmd->add_flag("--share-instances", args->share_instances, "as given to regard bake");
  cmd->add_option("--camera", args->cameras,
                  "a camera: ex,ey,ez,tx,ty,tz[,fov_deg] (eye and point looked at, metres; vertical field "
                  "of view); repeat for more. Default: cameras chosen from the attention");
  cmd->add_option("--per-target", args->per_target,
                  "automatic cameras: one for each of this many most attended targets, besides the scene's")
      ->capture_default_str();
  cmd->add_option("--width", args->options.width, "pixels")->capture_default_str();
  cmd->add_option("--height", args->options.height, "pixels")->capture_default_str();
  cmd->add_option("--samples", args->options.samples, "multisampling per pixel")->capture_default_str();
  cmd->add_option("--colormap", args->options.color.colormap,
                  "viridis, inferno, magma, plasma, turbo (or rainbow)")
      ->capture_default_str();
  cmd->add_option("--scale", args->scale,
                  "max, percentile or absolute: what maps to the top of the colour map")
      ->check(CLI::IsMember({"max", "percentile", "absolute"}));
  cmd->add_option("--percentile", args->options.color.percentile, "for --scale percentile")
      ->capture_default_str();
  cmd->add_option("--absolute-s", args->options.color.absolute_s, "for --scale absolute: seconds at the top");
  cmd->add_option("--opacity", args->options.opacity, "the heat map's cover over the surface")
      ->capture_default_str();
  cmd->add_flag("--no-heatmap", args->plain, "the original materials only");
  cmd->add_option(
         "--scene-colors", args->scene_colors,
         "the scene under the heat map: grey (its colours' luminance, so the map stands out) or original")
      ->capture_default_str();
  cmd->add_flag("--no-color-bar", args->no_color_bar, "leave out the colour bar and its scale");
  cmd->add_option("--out", args->out, "the folder for <camera>.png")->required();
  cmd->callback([args] {
    auto fail = [](const Status& s) { g_exit_code = Fail("render", s); };
    heatmap::RenderOptions& o = args->options;
    heatmap::ParseScale(args->scale, &o.color.scale);  // CLI11 has checked the name
    if (!heatmap::ParseSceneColors(args->scene_colors, &o.scene_colors))
      return fail(InvalidArgument("--scene-colors '" + args->scene_colors + "': expected grey or original"));
    if (std::string e = o.Check(); !e.empty()) return fail(InvalidArgument("options: " + e));
    std::vector<heatmap::Camera> cameras;
    for (std::size_t i = 0; i < args->cameras.size(); ++i) {
      auto c = ParseCamera(args->cameras[i], static_cast<int>(i));
      if (!c.ok()) return fail(c.status());
      cameras.push_back(*c);
    }
    ProgressLine progress;
    progress.Step("loading " + args->scene);
    auto loaded = LoadSceneTargets(args->scene, args->load, args->targets, args->share_instances,
                                   "to show attention on");
    if (!loaded.ok()) return fail(loaded.status());
    const scene::Scene* s = &loaded->scene;
    const scene::TargetSet* targets = &loaded->targets;
    std::vector<std::string> names;
    for (const scene::Target& t : targets->targets) names.push_back(t.name);
    progress.Step("reading the attention textures of " + std::to_string(names.size()) + " target(s)");
    auto set = heatmap::ReadAttentionSet(args->attention, names);
    if (!set.ok()) return fail(set.status());
    progress.Step("setting up the renderer");
    auto renderer = heatmap::Renderer::Create(*s, *targets, o);
    if (!renderer.ok()) return fail(renderer.status());
    progress.End();
    for (const std::string& w : (*renderer)->warnings()) std::printf("warning     %s\n", w.c_str());
    const double top = heatmap::TopValue(*set, o.color);
    if (Status a = (*renderer)->SetAttention(args->plain ? nullptr : &*set, top); !a.ok()) return fail(a);
    heatmap::ColorBar bar;
    bar.colormap = o.color.colormap, bar.top = top, bar.opacity = o.opacity;
    bar.caption = "attention, s per texel";
    const scene::SceneState rest = scene::RestState(*s);
    if (cameras.empty())
      cameras = heatmap::AutoCameras(*s, *targets, rest, &*set, static_cast<double>(o.width) / o.height,
                                     args->per_target);
    if (cameras.empty())
      return fail(InvalidArgument(args->scene + ": nothing to frame (no target has triangles)"));
    std::error_code ec;
    std::filesystem::create_directories(args->out, ec);
    if (ec) return fail(IoError(args->out + ": cannot create the folder (" + ec.message() + ")"));
    auto lock = FolderLock::Acquire(args->out, "regard render --out " + args->out);
    if (!lock.ok()) return fail(lock.status());
    std::printf("renderer    %s, %d x %d, %d samples\n", (*renderer)->renderer().c_str(), o.width, o.height,
                o.samples);
    for (const heatmap::Camera& c : cameras) {
      const auto t0 = std::chrono::steady_clock::now();
      progress.Step("rendering " + c.name);
      auto image = (*renderer)->Render(c, rest);
      if (!image.ok()) return fail(image.status());
      if (!args->plain && !args->no_color_bar && top > 0)
        if (Status b = heatmap::DrawColorBar(bar, &*image); !b.ok()) {
          std::printf("warning     %s; the pictures go without it\n", b.message().c_str());
          args->no_color_bar = true;
        }
      const std::string path = (std::filesystem::path(args->out) / (SafeFileName(c.name) + ".png")).string();
      if (Status w = heatmap::WriteRenderPng(*image, path); !w.ok()) return fail(w);
      progress.End();
      std::printf("picture     %-24s eye (%.2f, %.2f, %.2f) -> (%.2f, %.2f, %.2f), %.0f°, %.2f s -> %s\n",
                  c.name.c_str(), c.eye.x, c.eye.y, c.eye.z, c.look_at.x, c.look_at.y, c.look_at.z,
                  c.fov_y_deg, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                  path.c_str());
    }
  });
}

}  // namespace regard::app
