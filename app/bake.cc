// regard bake: viewing events with their points of regard (from `regard gaze`) into one Attention
// Texture per target — raw float32 EXR and a coloured PNG for each.
#include "regard/heatmap/bake.h"

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.h"
#include "progress.h"
#include "regard/core/events_tsv.h"
#include "regard/core/files.h"
#include "regard/core/hash.h"
#include "regard/heatmap/cpu_baker.h"
#include "regard/heatmap/export.h"
#include "regard/scene/poses.h"
#include "regard/scene/write.h"

namespace regard::app {

namespace {

// Each events file's viewer id: `given` (--viewer-ids) where there are any; else the files' stems
// (events.tsv: its folder's name); where two of those are the same (participants/*/por.tsv), every
// file's folder name. Ids that still clash are refused where each viewer gets a folder
// (`own_folders`): no viewer's textures may overwrite another's.
Result<std::vector<std::string>> ViewerIds(const std::vector<std::string>& files,
                                           const std::vector<std::string>& given, bool own_folders) {
  // The first id (in sorted order) that two files share; "" where all differ.
  auto repeated = [](std::vector<std::string> ids) {
    std::sort(ids.begin(), ids.end());
    const auto it = std::adjacent_find(ids.begin(), ids.end());
    return it == ids.end() ? std::string() : *it;
  };
  auto unique = [&](const std::vector<std::string>& ids) { return repeated(ids).empty(); };
  std::vector<std::string> ids;
  if (!given.empty()) {
    if (given.size() != files.size())
      return InvalidArgument("--viewer-ids: " + std::to_string(given.size()) + " id(s) for " +
                             std::to_string(files.size()) +
                             " events file(s); give one per file, in their order");
    for (const std::string& id : given) ids.push_back(FileName(id));
    if (!unique(ids))
      return InvalidArgument("--viewer-ids: an id is given twice (each names a viewer's folder)");
    return ids;
  }
  for (const std::string& file : files) {
    const std::filesystem::path path(file);
    std::string name = path.stem().string();
    if (name.rfind("events", 0) == 0 && path.has_parent_path()) name = path.parent_path().filename().string();
    ids.push_back(FileName(name));
  }
  if (unique(ids)) return ids;
  std::vector<std::string> folders;
  for (const std::string& file : files)
    folders.push_back(FileName(std::filesystem::absolute(file).parent_path().filename().string()));
  if (unique(folders)) return folders;
  if (!own_folders) return ids;
  return InvalidArgument(
      "--events: two files would both be viewer '" + repeated(ids) +
      "' (by their names and by their folders'); name the viewers with --viewer-ids, one per file");
}

struct BakeArgs {
  std::string scene, out, kernel = "gaussian", visibility = "exact", scale = "max", object_poses,
                          backend = "cpu";
  std::vector<std::string> targets, events, viewer_ids;
  std::string registration;
  scene::LoadOptions load;
  bool share_instances = false, loop = false, per_viewer = false;
  heatmap::BakeOptions options;
  heatmap::ColorOptions color;
  double animation_start_s = 0, max_memory_gb = 0;
  bool json = false;
};

// The events files, one viewer each, in their order; a file without any point of regard is refused
// (regard gaze places them). *total: the events in them all.
Result<std::vector<std::vector<ViewingEvent>>> ReadViewers(const std::vector<std::string>& files,
                                                           ProgressLine* progress, std::size_t* total) {
  std::vector<std::vector<ViewingEvent>> viewers;
  *total = 0;
  progress->Step("reading " + std::to_string(files.size()) + " events file(s)", files.size());
  for (const std::string& file : files) {
    REGARD_ASSIGN_OR_RETURN(std::vector<ViewingEvent> events, ReadEventsTsv(file));
    if (std::none_of(events.begin(), events.end(), [](const ViewingEvent& e) { return e.point_of_regard; }))
      return InvalidArgument(file + ": no event has a point of regard (run regard gaze on it first)");
    *total += events.size();
    viewers.push_back(std::move(events));
    progress->Add(1);
  }
  return viewers;
}

// How the scene moves during these events: its animations from the first event on (plus
// --animation-start-s), looped or not, and the tracked poses of --object-poses.
Result<scene::Motion> MotionOf(const BakeArgs& args, const scene::Scene& s,
                               const std::vector<std::vector<ViewingEvent>>& viewers) {
  scene::Motion motion;
  Timestamp first = std::numeric_limits<Timestamp>::max();
  for (const auto& v : viewers)
    if (!v.empty()) first = std::min(first, v.front().start);
  motion.animation_start =
      (first == std::numeric_limits<Timestamp>::max() ? 0 : first) + FromSeconds(args.animation_start_s);
  motion.loop = args.loop;
  if (!args.object_poses.empty()) {
    scene::PoseFileOptions po;
    REGARD_RETURN_IF_ERROR(ReadRegistration(args.registration, &po));
    REGARD_ASSIGN_OR_RETURN(motion.tracks, scene::ReadNodeTracks(s, args.object_poses, po));
  }
  return motion;
}

// The bake's provenance: the scene's bytes (with its external files), each events file's, and the
// settings text (heatmap::SettingsText), hashed.
Result<std::string> InputsHash(const BakeArgs& args, const scene::Scene& s, const std::string& settings) {
  Hasher inputs;
  REGARD_RETURN_IF_ERROR(inputs.AddFile(args.scene));
  for (const std::string& f : s.external_files) REGARD_RETURN_IF_ERROR(inputs.AddFile(f));
  for (const std::string& file : args.events) REGARD_RETURN_IF_ERROR(inputs.AddFile(file));
  inputs.Add(settings);
  return inputs.Hex();
}

// What a bake's output says, on stdout (lines) or as JSON at the end (--json).
struct BakeReport {
  bool text = true;
  nlohmann::json json;
  void Line(const char* format, auto... values) const {
    if (text) std::printf(format, values...);
  }
};

// One set's EXR and PNGs in `dir` (heatmap::WriteBakedSet); with `overlays`, also the emissive
// layers, read back as the scene's overlays; with `verbose`, a line (and a JSON entry) per target.
Status WriteSet(const BakeArgs& args, const heatmap::Baker& baker, const scene::TargetSet& targets,
                const heatmap::AttentionSet& set, heatmap::SetWriteOptions wo,
                const std::filesystem::path& dir, std::vector<scene::TextureOverlay>* overlays, bool verbose,
                ProgressLine* progress, BakeReport* report) {
  wo.emissive = overlays != nullptr;
  progress->Step("writing " + std::to_string(set.textures.size()) + " textures to " + dir.string());
  REGARD_ASSIGN_OR_RETURN(std::vector<std::size_t> written, heatmap::WriteBakedSet(baker, set, dir, wo));
  progress->End();
  if (overlays) {
    REGARD_ASSIGN_OR_RETURN(*overlays, heatmap::ReadOverlays(targets, written, dir, ".emissive.png",
                                                             "attention ", args.options.uv_set));
  }
  if (!verbose) return OkStatus();
  for (std::size_t i : written) {
    const heatmap::AttentionTexture& t = set.textures[i];
    const std::string base = (dir / FileName(set.names[i])).string();
    std::size_t attended = 0;
    for (float x : t.ToFloat()) attended += x > 0;
    report->json["targets"].push_back({{"name", set.names[i]},
                                       {"peak_s", t.Max()},
                                       {"texels_attended", attended},
                                       {"blocks", t.blocks_allocated()},
                                       {"exr", base + ".exr"},
                                       {"png", base + ".png"}});
    report->Line("target      %-24s peak %.4f s  %zu texels attended  %zu blocks  -> %s.exr, .png\n",
                 set.names[i].c_str(), t.Max(), attended, t.blocks_allocated(), base.c_str());
  }
  return OkStatus();
}

// The memory the bake took: this process's peak, the textures', and the texel surfaces' (cpu).
void ReportMemory(const heatmap::Baker& baker, const heatmap::AttentionSet& sum, BakeReport* report) {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  std::size_t texture_bytes = 0;
  for (const auto& t : sum.textures) texture_bytes += t.bytes();
  const auto* cpu = dynamic_cast<const heatmap::CpuBaker*>(&baker);
  const double surface_mb = cpu ? static_cast<double>(cpu->surface_bytes()) / 1e6 : 0.0;
  report->Line("memory      %.0f MB peak (textures %.1f MB, texel surfaces %.1f MB; %s baker)\n", peak_mb,
               static_cast<double>(texture_bytes) / 1e6, surface_mb, baker.backend().c_str());
  report->json["memory"] = {{"peak_mb", peak_mb},
                            {"textures_mb", static_cast<double>(texture_bytes) / 1e6},
                            {"texel_surfaces_mb", surface_mb}};
}

// regard bake: the events files baked into one set (and one a viewer with --per-viewer), written
// with their provenance, the heat-mapped scene beside them.
Status Bake(BakeArgs& args) {
  BakeReport report;
  report.text = !args.json;
  report.json = {{"out", args.out},
                 {"targets", nlohmann::json::array()},
                 {"viewers", nlohmann::json::array()},
                 {"warnings", nlohmann::json::array()}};
  heatmap::BakeOptions& o = args.options;
  o.max_memory_bytes = static_cast<std::uint64_t>(args.max_memory_gb * 1e9);
  heatmap::ParseKernel(args.kernel, &o.model.kernel);  // CLI11 has checked the names
  heatmap::ParseVisibility(args.visibility, &o.visibility);
  heatmap::ParseScale(args.scale, &args.color.scale);
  if (std::string e = o.Check(); !e.empty()) return InvalidArgument("options: " + e);
  if (std::string e = args.color.Check(); !e.empty()) return InvalidArgument("--" + e);
  ProgressLine progress;
  progress.Step("loading " + args.scene);
  REGARD_ASSIGN_OR_RETURN(SceneTargets loaded, LoadSceneTargets(args.scene, args.load, args.targets,
                                                                args.share_instances, "to bake into"));
  const scene::Scene& s = loaded.scene;
  const scene::TargetSet& targets = loaded.targets;
  REGARD_ASSIGN_OR_RETURN(const std::vector<std::string> names,
                          ViewerIds(args.events, args.viewer_ids, args.per_viewer));
  std::size_t total_events = 0;
  REGARD_ASSIGN_OR_RETURN(const auto viewers, ReadViewers(args.events, &progress, &total_events));
  REGARD_ASSIGN_OR_RETURN(const scene::Motion motion, MotionOf(args, s, viewers));
  REGARD_ASSIGN_OR_RETURN(scene::RayCaster caster, scene::RayCaster::Create(s));
  const bool moves = !s.animations.empty() || !motion.tracks.empty();
  heatmap::Backend backend = heatmap::Backend::kCpu;
  heatmap::ParseBackend(args.backend, &backend);
  std::string note;
  progress.Step("preparing the texel surfaces of " + std::to_string(targets.targets.size()) + " target(s)");
  REGARD_ASSIGN_OR_RETURN(
      const std::unique_ptr<heatmap::Baker> baker,
      heatmap::MakeBaker(backend, s, targets, &caster, moves ? &motion : nullptr, o, &note));
  progress.End();
  // One writer an output folder: a second bake (or a study run) into it is refused, not interleaved.
  std::error_code made_out;
  std::filesystem::create_directories(args.out, made_out);
  if (made_out) return IoError(args.out + ": cannot create the folder (" + made_out.message() + ")");
  REGARD_ASSIGN_OR_RETURN(FolderLock lock, FolderLock::Acquire(args.out, "regard bake --out " + args.out));
  if (!note.empty()) report.Line("backend     %s\n", note.c_str());
  report.json["backend_note"] = note;
  const std::string settings = heatmap::SettingsText(o, backend);
  REGARD_ASSIGN_OR_RETURN(const std::string inputs_hash, InputsHash(args, s, settings));

  heatmap::AttentionSet sum;
  std::vector<heatmap::AttentionSet> sets(viewers.size());
  heatmap::BakeStats st;
  const auto t0 = std::chrono::steady_clock::now();
  progress.Step("baking " + std::to_string(total_events) + " events", total_events);
  baker->SetProgress(progress.Adder());
  for (std::size_t v = 0; v < viewers.size(); ++v) {
    st += baker->Bake(viewers[v], &sets[v]);
    sum += sets[v];
  }
  const double bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.End();
  report.json["events"] = {{"with_point_of_regard", st.events}, {"total", total_events},
                           {"files", viewers.size()},           {"painted", st.baked},
                           {"texel_updates", st.texel_updates}, {"visibility_rays", st.visibility_rays},
                           {"shadow_maps", st.shadow_maps},     {"bake_s", bake_s}};
  report.Line(
      "events      %zu with a point of regard of %zu in %zu file(s); %zu painted (%zu texel updates, %zu "
      "visibility rays, %zu shadow maps) in %.3f s\n",
      st.events, total_events, viewers.size(), st.baked, st.texel_updates, st.visibility_rays, st.shadow_maps,
      bake_s);

  heatmap::SetWriteOptions wo;
  wo.color = args.color;
  wo.jobs = o.jobs;
  wo.metadata = {{"units", "seconds of attention per texel"},
                 {"kernel", args.kernel},
                 {"theta_deg", std::to_string(o.model.theta_deg)},
                 {"cutoff_sigmas", std::to_string(o.model.cutoff_sigmas)},
                 {"visibility", args.visibility},
                 {"settings", settings},
                 {"inputs_hash", inputs_hash},
                 {"scene", args.scene},
                 {"version", REGARD_VERSION}};
  std::string everyone;
  for (const std::string& n : names) everyone += (everyone.empty() ? "" : ",") + n;
  wo.metadata["viewers"] = everyone;
  std::vector<scene::TextureOverlay> overlays;
  const bool verbose = sum.textures.size() <= 24 || args.json;
  REGARD_RETURN_IF_ERROR(
      WriteSet(args, *baker, targets, sum, wo, args.out, &overlays, verbose, &progress, &report));
  if (!verbose)
    report.Line("targets     %zu textures -> %s/<target>.exr, .png\n", sum.textures.size(), args.out.c_str());
  if (args.per_viewer)
    for (std::size_t v = 0; v < sets.size(); ++v) {
      const auto dir = std::filesystem::path(args.out) / "viewers" / names[v];
      wo.metadata["viewers"] = names[v];
      REGARD_RETURN_IF_ERROR(
          WriteSet(args, *baker, targets, sets[v], wo, dir, nullptr, false, &progress, &report));
      report.json["viewers"].push_back(
          {{"id", names[v]}, {"events", viewers[v].size()}, {"dir", dir.string()}});
      report.Line("viewer      %-24s %zu events -> %s/\n", names[v].c_str(), viewers[v].size(),
                  dir.string().c_str());
    }
  const std::string glb = (std::filesystem::path(args.out) / "scene_attention.glb").string();
  progress.Step("writing " + glb);
  REGARD_RETURN_IF_ERROR(scene::WriteSceneWithOverlays(s, overlays, glb));
  progress.End();
  report.Line("scene       %s (each target's heat map as an emissive layer over its own material)\n",
              glb.c_str());
  ReportMemory(*baker, sum, &report);
  for (const std::string& w : baker->warnings()) {
    report.Line("warning     %s\n", w.c_str());
    report.json["warnings"].push_back(w);
  }
  report.json["scene"] = glb;
  report.json["baker"] = baker->backend();
  if (args.json) std::printf("%s\n", report.json.dump(2).c_str());
  return OkStatus();
}
}  // namespace

void AddBake(CLI::App& app) {
  auto args = std::make_shared<BakeArgs>();
  CLI::App* cmd =
      app.add_subcommand("bake", "Bake viewing events into per-target Attention Textures (EXR and PNG)");
  cmd->add_option("--scene", args->scene, "the scene (.gltf/.glb)")->required();
  cmd->add_option("--events", args->events,
                  "events.tsv files with points of regard (from regard gaze), one per viewer; all are summed")
      ->required();
  cmd->add_flag("--per-viewer", args->per_viewer,
                "also write each events file's own textures under OUT/viewers/<id>/ (the id: the file's "
                "stem, or its folder's for events.tsv or where stems repeat, as in participants/*/por.tsv)");
  cmd->add_option("--viewer-ids", args->viewer_ids, "the viewers' ids, one per --events file, in their order")
      ->type_name("ID");
  AddResourceFolders(cmd, &args->load);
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
  cmd->add_option("--max-memory", args->max_memory_gb,
                  "GB the bake may take (default: what this machine has); a bake estimated to need more is "
                  "refused before it starts")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--theta-deg", args->options.model.theta_deg, "angular spread of the attention (1 σ)")
      ->capture_default_str();
  cmd->add_option("--cutoff-sigmas", args->options.model.cutoff_sigmas, "nothing beyond this many σ")
      ->capture_default_str();
  cmd->add_flag("--along-depth", args->options.model.along_depth,
                "stretch the Gaussian along the line of sight by each event's depth σ (vergence estimates)");
  cmd->add_option("--kernel", args->kernel, "gaussian (3D, default) or cone (the older projected maps)")
      ->check(CLI::IsMember({"gaussian", "cone"}));
  cmd->add_option(
         "--backend", args->backend,
         "cpu (the reference), gl (OpenGL on headless EGL: shadow-map visibility), or auto (gl where it "
         "can, else cpu, and says which)")
      ->check(CLI::IsMember({"cpu", "gl", "auto"}));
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
  AddRegistration(cmd, &args->registration);
  cmd->add_option("--animation-start-s", args->animation_start_s,
                  "seconds from the first event at which the glTF animations start");
  cmd->add_flag("--loop", args->loop, "loop the glTF animations");
  cmd->add_option("--out", args->out, "the folder for <target>.exr and <target>.png")->required();
  cmd->add_flag("--json", args->json,
                "print the summary as JSON (on stdout; progress and warnings stay on stderr)");
  cmd->callback([args] {
    if (Status s = Bake(*args); !s.ok()) g_exit_code = Fail("bake", s);
  });
}

}  // namespace regard::app
