// regard synth-scene: a procedural supermarket shelf as GLB (deterministic from a seed), and
// optionally simulated looks at its products as an events.tsv with points of regard, ready for
// regard bake.
#include "regard/scene/synth.h"

#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "regard/core/events_tsv.h"
#include "regard/scene/targets.h"

namespace regard::app {

void AddSynthScene(CLI::App& app) {
  struct Args {
    std::string out, occluder = "none", looks_out;
    scene::SupermarketOptions scene;
    scene::LookOptions looks;
    double video_sphere_m = 0;
    std::vector<double> centre;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "synth-scene",
      "Write a procedural supermarket shelf (GLB) and, optionally, simulated looks at its products");
  cmd->add_option("OUT", args->out, "the scene file (.glb or .gltf)")->required();
  cmd->add_option("--seed", args->scene.seed, "random seed (the same seed writes the same file)")
      ->capture_default_str();
  cmd->add_option("--bays", args->scene.bays, "shelf sections, 1 m wide each")->capture_default_str();
  cmd->add_option("--shelves", args->scene.shelves, "boards per bay")->capture_default_str();
  cmd->add_option("--products", args->scene.products, "products over all boards")->capture_default_str();
  cmd->add_option("--triangles", args->scene.triangles,
                  "subdivide the products until the scene has about this many triangles (0: least detail)")
      ->capture_default_str();
  cmd->add_option("--occluder", args->occluder, "none, fence, lattice or glass, in front of the shelf")
      ->check(CLI::IsMember({"none", "fence", "lattice", "glass"}));
  cmd->add_option("--occluder-distance-m", args->scene.occluder_distance_m, "metres in front of the shelf")
      ->capture_default_str();
  cmd->add_option("--label-resolution", args->scene.label_resolution, "pixels per side of each label texture")
      ->capture_default_str();
  cmd->add_option("--looks", args->looks.count, "simulated looks at the products (with --looks-out)")
      ->capture_default_str();
  cmd->add_option("--looks-out", args->looks_out, "write the looks as events.tsv with points of regard here");
  cmd->add_option(
      "--video-sphere", args->video_sphere_m,
      "instead of a shelf: the sphere a 360° video is shown on, this radius in metres (node 'video', "
      "equirectangular UVs, seen from inside)");
  cmd->add_option("--centre", args->centre, "the video sphere's centre X Y Z (where the viewer's head is)")
      ->expected(3);
  cmd->callback([args] {
    auto fail = [](const Status& s) { g_exit_code = Fail("synth-scene", s); };
    scene::ParseOccluder(args->occluder, &args->scene.occluder);
    args->looks.seed = args->scene.seed;
    if (const auto parent = std::filesystem::path(args->out).parent_path(); !parent.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(parent, ec);
      if (ec) return fail(IoError(parent.string() + ": cannot create the folder: " + ec.message()));
    }
    if (args->video_sphere_m > 0) {
      scene::VideoSphereOptions vo;
      vo.radius_m = args->video_sphere_m;
      if (!args->centre.empty()) vo.centre = Vec3d(args->centre[0], args->centre[1], args->centre[2]);
      auto tris = scene::WriteVideoSphere(vo, args->out);
      if (!tris.ok()) return fail(tris.status());
      std::printf("scene       %s: a %.1f m video sphere at (%.3f, %.3f, %.3f), %zu triangles\n",
                  args->out.c_str(), vo.radius_m, vo.centre.x, vo.centre.y, vo.centre.z, *tris);
      return;
    }
    auto info = scene::WriteSupermarket(args->scene, args->out);
    if (!info.ok()) return fail(info.status());
    std::printf(
        "scene       %s: %d products on %d bays × %d boards, %zu triangles (detail %d), occluder %s\n",
        args->out.c_str(), info->products, args->scene.bays, args->scene.shelves, info->triangles,
        info->detail, args->occluder.c_str());
    if (args->looks_out.empty()) return;
    auto s = scene::LoadScene(args->out);
    if (!s.ok()) return fail(s.status());
    scene::TargetOptions to;
    to.patterns = {"product_*"};
    auto targets = scene::SelectTargets(*s, to);
    if (!targets.ok()) return fail(targets.status());
    std::vector<int> nodes;
    for (const scene::Target& t : targets->targets) nodes.push_back(t.nodes[0]);
    auto caster = scene::RayCaster::Create(*s);
    if (!caster.ok()) return fail(caster.status());
    const std::vector<ViewingEvent> looks = scene::SimulateLooks(*s, *caster, nodes, args->looks);
    const std::filesystem::path parent = std::filesystem::path(args->looks_out).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    if (ec) return fail(IoError(parent.string() + ": cannot create the folder: " + ec.message()));
    if (Status w = WriteEventsTsv(looks, 0, args->looks_out); !w.ok()) return fail(w);
    std::printf("looks       %s: %zu fixations with points of regard\n", args->looks_out.c_str(),
                looks.size());
  });
}

}  // namespace regard::app
