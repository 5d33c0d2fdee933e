// regard bake: viewing events with their points of regard (from `regard gaze`) into one Attention
// Texture per target — raw float32 EXR and a coloured PNG for each.
#include "regard/heatmap/bake.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>

#include "commands.h"
#include "regard/fixations/events_tsv.h"
#include "regard/heatmap/export.h"
#include "regard/scene/poses.h"
#include "regard/scene/write.h"

namespace regard::app {

void AddBake(CLI::App& app) {
  struct Args {
    std::string scene, events, out, kernel = "gaussian", visibility = "exact", scale = "max", object_poses;
    std::vector<std::string> targets;
    bool share_instances = false, loop = false;
    heatmap::BakeOptions options;
    heatmap::ColorOptions color;
    double animation_start_s = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("bake", "Bake viewing events into per-target Attention Textures (EXR and PNG)");
  cmd->add_option("--scene", args->scene, "the scene (.gltf/.glb)")->required();
  cmd->add_option("--events", args->events, "an events.tsv with points of regard (from regard gaze)")
      ->required();
  cmd->add_option("--targets", args->targets,
                  "name patterns of the target nodes (default: every node with UVs)");
  cmd->add_flag("--share-instances", args->share_instances, "nodes showing the same mesh share one texture");
  cmd->add_option("--resolution", args->options.resolution,
                  "texels per side of each texture; 0: per target, from its area and --near-m")
      ->capture_default_str();
  cmd->add_option("--near-m", args->options.near_m, "automatic resolution: the nearest viewing distance")
      ->capture_default_str();
  cmd->add_option("--max-resolution", args->options.max_resolution, "automatic resolution: the cap")
      ->capture_default_str();
  cmd->add_option("--theta-deg", args->options.model.theta_deg, "angular spread of the attention (1 σ)")
      ->capture_default_str();
  cmd->add_option("--cutoff-sigmas", args->options.model.cutoff_sigmas, "nothing beyond this many σ")
      ->capture_default_str();
  cmd->add_option("--kernel", args->kernel, "gaussian (3D, default) or cone (the older projected maps)")
      ->check(CLI::IsMember({"gaussian", "cone"}));
  cmd->add_option("--visibility", args->visibility,
                  "exact (a ray per eye and texel), shadowmap (a depth map per eye and event) or none")
      ->check(CLI::IsMember({"exact", "shadowmap", "none"}));
  cmd->add_option("--shadow-map-resolution", args->options.shadow_map_resolution,
                  "pixels per side of each eye's depth map")
      ->capture_default_str();
  cmd->add_option("--jobs", args->options.jobs, "threads (0: one per core)")->capture_default_str();
  cmd->add_option("--colormap", args->color.colormap, "viridis, inferno, magma, plasma, turbo (or rainbow)")
      ->capture_default_str();
  cmd->add_option("--scale", args->scale,
                  "max, percentile or absolute: what maps to the top of the colour map")
      ->check(CLI::IsMember({"max", "percentile", "absolute"}));
  cmd->add_option("--percentile", args->color.percentile, "for --scale percentile")->capture_default_str();
  cmd->add_option("--absolute-s", args->color.absolute_s, "for --scale absolute: seconds at the top");
  cmd->add_option("--object-poses", args->object_poses, "tracked poses of scene nodes (a pose file)");
  cmd->add_option("--animation-start-s", args->animation_start_s,
                  "seconds from the first event at which the glTF animations start");
  cmd->add_flag("--loop", args->loop, "loop the glTF animations");
  cmd->add_option("--out", args->out, "the folder for <target>.exr and <target>.png")->required();
  cmd->callback([args] {
    auto fail = [](const Status& s) { g_exit_code = Fail("bake", s); };
    heatmap::BakeOptions& o = args->options;
    o.model.kernel = args->kernel == "cone" ? heatmap::Kernel::kCone : heatmap::Kernel::kGaussian3d;
    heatmap::ParseVisibility(args->visibility, &o.visibility);
    args->color.scale = args->scale == "percentile" ? heatmap::Scale::kPercentile
                        : args->scale == "absolute" ? heatmap::Scale::kAbsolute
                                                    : heatmap::Scale::kMax;
    if (std::string e = o.Check(); !e.empty()) return fail(InvalidArgument("options: " + e));
    if (std::string e = args->color.Check(); !e.empty()) return fail(InvalidArgument("--" + e));
    auto s = scene::LoadScene(args->scene);
    if (!s.ok()) return fail(s.status());
    scene::TargetOptions to;
    to.patterns = args->targets;
    to.share_instances = args->share_instances;
    auto targets = scene::SelectTargets(*s, to);
    if (!targets.ok()) return fail(targets.status());
    if (targets->targets.empty())
      return fail(InvalidArgument(args->scene + ": no target has UVs to bake into"));
    auto events = fixations::ReadEventsTsv(args->events);
    if (!events.ok()) return fail(events.status());
    std::size_t with_por = 0;
    for (const ViewingEvent& e : *events) with_por += e.point_of_regard.has_value();
    if (with_por == 0)
      return fail(
          InvalidArgument(args->events + ": no event has a point of regard (run regard gaze on it first)"));
    scene::Motion motion;
    motion.animation_start =
        (events->empty() ? 0 : events->front().start) + FromSeconds(args->animation_start_s);
    motion.loop = args->loop;
    if (!args->object_poses.empty()) {
      auto tracks = scene::ReadNodeTracks(*s, args->object_poses);
      if (!tracks.ok()) return fail(tracks.status());
      motion.tracks = std::move(*tracks);
    }
    auto caster = scene::RayCaster::Create(*s);
    if (!caster.ok()) return fail(caster.status());
    const bool moves = !s->animations.empty() || !motion.tracks.empty();
    auto baker = heatmap::CpuBaker::Create(*s, *targets, &*caster, moves ? &motion : nullptr, o);
    if (!baker.ok()) return fail(baker.status());
    heatmap::AttentionSet set;
    const auto t0 = std::chrono::steady_clock::now();
    const heatmap::BakeStats st = baker->Bake(*events, &set);
    const double bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::error_code ec;
    std::filesystem::create_directories(args->out, ec);
    if (ec) return fail(IoError(args->out + ": cannot create the folder: " + ec.message()));
    std::vector<const heatmap::AttentionTexture*> all;
    for (const auto& t : set.textures) all.push_back(&t);
    const double top = heatmap::TopValue(all, args->color);
    std::printf(
        "events      %zu with a point of regard of %zu; %zu painted (%zu texel updates, %zu visibility "
        "rays) in %.3f s\n",
        st.events, events->size(), st.baked, st.texel_updates, st.visibility_rays, bake_s);
    std::vector<scene::TextureOverlay> overlays;
    for (std::size_t i = 0; i < set.textures.size(); ++i) {
      const std::string base = (std::filesystem::path(args->out) / FileName(set.names[i])).string();
      const std::map<std::string, std::string> meta = {
          {"units", "seconds of attention per texel"},
          {"target", set.names[i]},
          {"kernel", args->kernel},
          {"theta_deg", std::to_string(o.model.theta_deg)},
          {"cutoff_sigmas", std::to_string(o.model.cutoff_sigmas)},
          {"visibility", args->visibility},
          {"events", args->events},
          {"scene", args->scene},
          {"version", REGARD_VERSION}};
      if (Status w = heatmap::WriteAttentionExr(set.textures[i], base + ".exr", meta); !w.ok())
        return fail(w);
      if (Status w = heatmap::WriteHeatmapPng(set.textures[i], top, args->color, base + ".png"); !w.ok())
        return fail(w);
      if (Status w = heatmap::WriteEmissivePng(set.textures[i], top, args->color, base + ".emissive.png");
          !w.ok())
        return fail(w);
      std::ifstream png(base + ".emissive.png", std::ios::binary);
      overlays.push_back(
          scene::TextureOverlay{targets->targets[i].nodes,
                                {std::istreambuf_iterator<char>(png), std::istreambuf_iterator<char>()},
                                "attention " + set.names[i],
                                o.uv_set});
      std::size_t attended = 0;
      for (float v : set.textures[i].ToFloat()) attended += v > 0;
      std::printf("target      %-24s peak %.4f s  %zu texels attended  %zu tiles  -> %s.exr, .png\n",
                  set.names[i].c_str(), set.textures[i].Max(), attended, set.textures[i].tiles_allocated(),
                  base.c_str());
    }
    const std::string glb = (std::filesystem::path(args->out) / "scene_attention.glb").string();
    if (Status w = scene::WriteSceneWithOverlays(*s, overlays, glb); !w.ok()) return fail(w);
    std::printf("scene       %s (each target's heat map as an emissive layer over its own material)\n",
                glb.c_str());
  });
}

}  // namespace regard::app
