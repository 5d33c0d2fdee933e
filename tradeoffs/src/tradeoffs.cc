// The trade-offs of the Attention Texture bakers, measured on a synthetic supermarket shelf.
#include "regard/tradeoffs/tradeoffs.h"

#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <thread>

#include "regard/core/events_tsv.h"
#include "regard/core/random.h"
#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"
#include "regard/gaze/por.h"
#include "regard/heatmap/bake.h"
#include "regard/heatmap/cpu_baker.h"
#include "regard/heatmap/export.h"
#include "regard/heatmap/seams.h"
#include "regard/ingest/ingest.h"
#include "regard/scene/shapes.h"
#include "regard/scene/synth.h"
#include "regard/studies/run.h"
#include "regard/studies/simulate.h"
#include "regard/studies/stats.h"
#include "regard/studies/study.h"

namespace regard::tradeoffs {
namespace {

namespace fs = std::filesystem;
namespace hm = heatmap;

// A shelf with its targets, ray caster and simulated looks, and what it is, for the charts.
struct Shelf : scene::Shelf {
  std::string description;
};

// Loads the shelf written at `path` (scene::LoadShelf) with `looks` simulated fixations.
Status LoadShelf(const std::string& path, std::size_t looks, Shelf* s) {
  scene::LookOptions lo;
  lo.count = looks;
  REGARD_ASSIGN_OR_RETURN(static_cast<scene::Shelf&>(*s), scene::LoadShelf(path, lo));
  return OkStatus();
}

Result<Shelf> MakeShelf(bool quick, scene::Occluder occluder, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "regard_tradeoffs";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return IoError(dir.string() + ": cannot create the folder: " + ec.message());
  scene::SupermarketOptions o;
  o.bays = quick ? 1 : 2;
  o.products = quick ? 12 : 40;
  o.triangles = quick ? 0 : 100'000;
  o.occluder = occluder;
  o.label_resolution = 32;
  const std::string path = (dir / (name + (quick ? "_quick" : "") + ".glb")).string();
  REGARD_ASSIGN_OR_RETURN(scene::SupermarketInfo info, scene::WriteSupermarket(o, path));
  Shelf s;
  REGARD_RETURN_IF_ERROR(LoadShelf(path, quick ? 60 : 400, &s));
  s.description = "synthetic shelf: " + std::to_string(info.products) + " products, " +
                  std::to_string(info.triangles) + " triangles" +
                  (occluder == scene::Occluder::kFence ? ", behind a fence" : "") + "; " +
                  std::to_string(s.looks.size()) + " simulated fixations from 0.8–1.6 m";
  return s;
}

struct Baked {
  hm::AttentionSet set;
  std::vector<std::vector<std::uint8_t>> coverage;
  hm::BakeStats stats;
  double seconds = 0;  // the bake alone
  std::size_t surface_bytes = 0;
  std::size_t unshared_surface_bytes = 0;  // each target's surface counted on its own
  std::string backend;
};

Result<Baked> Bake(Shelf& s, const hm::BakeOptions& o, hm::Backend backend = hm::Backend::kCpu) {
  REGARD_ASSIGN_OR_RETURN(std::unique_ptr<hm::Baker> baker,
                          hm::MakeBaker(backend, s.scene, s.targets, &*s.caster, nullptr, o));
  Baked b;
  // The fastest of three bakes of the same events (the first one's set and counts are kept).
  for (int rep = 0; rep < 3; ++rep) {
    hm::AttentionSet set;
    const auto t0 = std::chrono::steady_clock::now();
    const hm::BakeStats stats = baker->Bake(s.looks, &set);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rep == 0) b.set = std::move(set), b.stats = stats, b.seconds = seconds;
    b.seconds = std::min(b.seconds, seconds);
  }
  for (std::size_t i = 0; i < b.set.textures.size(); ++i) b.coverage.push_back(baker->Coverage(i));
  if (const auto* cpu = dynamic_cast<const hm::CpuBaker*>(baker.get())) {
    b.surface_bytes = cpu->surface_bytes();
    for (std::size_t i = 0; i < b.set.textures.size(); ++i) b.unshared_surface_bytes += cpu->surface_bytes(i);
  }
  b.backend = baker->backend();
  return b;
}

double PerEvent(const Baked& b, const Shelf& s) {
  return b.seconds / static_cast<double>(std::max<std::size_t>(1, s.looks.size()));
}

double TextureMb(const hm::AttentionSet& set) {
  std::size_t bytes = 0;
  for (const auto& t : set.textures) bytes += t.bytes();
  return static_cast<double>(bytes) / 1e6;
}

// Σ|a − b| / Σ a over every texel of every target (same resolutions).
double RelativeL1(const hm::AttentionSet& reference, const hm::AttentionSet& other) {
  double num = 0, den = 0;
  for (std::size_t t = 0; t < reference.textures.size(); ++t) {
    const std::vector<float> a = reference.textures[t].ToFloat(), b = other.textures[t].ToFloat();
    for (std::size_t i = 0; i < a.size(); ++i) num += std::abs(a[i] - b[i]), den += a[i];
  }
  return den > 0 ? num / den : 0;
}

// How well `low` reproduces `high` where a viewer looks it up: each of high's texels against low
// sampled bilinearly at the same UV (low's seams dilated first, as the exports do), Σ|·| / Σ high.
double ReconstructionL1(const Baked& high, const Baked& low) {
  double num = 0, den = 0;
  for (std::size_t t = 0; t < high.set.textures.size(); ++t) {
    if (!high.set.textures[t].blocks_allocated() && !low.set.textures[t].blocks_allocated())
      continue;  // no attention
    const int R = high.set.textures[t].resolution(), r = low.set.textures[t].resolution();
    const std::vector<float> hi = high.set.textures[t].ToFloat();
    std::vector<float> lo = low.set.textures[t].ToFloat();
    hm::DilateIntoGutters(&lo, r, low.coverage[t], hm::ColorOptions{}.dilate_texels);
    auto at = [&](int x, int y) {
      x = std::clamp(x, 0, r - 1), y = std::clamp(y, 0, r - 1);
      return static_cast<double>(lo[static_cast<std::size_t>(y) * r + x]);
    };
    for (int y = 0; y < R; ++y)
      for (int x = 0; x < R; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * R + x;
        if (!high.coverage[t][i]) continue;
        const double u = (x + 0.5) / R * r - 0.5, v = (y + 0.5) / R * r - 0.5;
        const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
        const double fx = u - x0, fy = v - y0;
        const double s = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
                         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
        num += std::abs(hi[i] - s), den += hi[i];
      }
  }
  return den > 0 ? num / den : 0;
}

void Say(const Options& o, const std::string& line) {
  if (o.progress) o.progress(line);
}

Result<TradeOff> Resolution(const Options& opt) {
  REGARD_ASSIGN_OR_RETURN(Shelf s, MakeShelf(opt.quick, scene::Occluder::kNone, "shelf"));
  TradeOff t;
  t.name = "resolution";
  t.title = "Attention Texture resolution";
  t.cost_unit = "event";
  const int reference = opt.quick ? 512 : 2048;
  t.reference = std::to_string(reference) + "² texels per target";
  t.error_label = "relative L1 of the texture looked up bilinearly, against " + t.reference;
  t.scene = s.description + "; visibility none (the resolution's own effect), one thread";
  t.note =
      "Coarser textures are cheaper to bake and hold, and blur the attention; the automatic policy (the "
      "default in studies) sizes each target so a texel is σ/2 at 0.5 m.";
  hm::BakeOptions o;
  o.visibility = hm::Visibility::kNone;
  o.jobs = 1;
  o.resolution = reference;
  Say(opt, "resolution  reference " + std::to_string(reference) + "²");
  REGARD_ASSIGN_OR_RETURN(Baked ref, Bake(s, o));
  std::vector<int> settings =
      opt.quick ? std::vector<int>{32, 64, 128, 256, 0} : std::vector<int>{64, 128, 256, 512, 1024, 0};
  for (int r : settings) {
    o.resolution = r;
    REGARD_ASSIGN_OR_RETURN(Baked b, Bake(s, o));
    Point p;
    p.setting = r ? std::to_string(r) + "²" : "automatic";
    p.seconds = PerEvent(b, s);
    p.error = ReconstructionL1(ref, b);
    p.is_default = r == 0;
    p.extra["texture_mb"] = TextureMb(b.set);
    p.extra["surface_mb"] = static_cast<double>(b.surface_bytes) / 1e6;
    p.extra["texel_updates_per_event"] = static_cast<double>(b.stats.texel_updates) /
                                         static_cast<double>(std::max<std::size_t>(1, s.looks.size()));
    if (r == 0) {
      int lo = 1 << 30, hi = 0;
      for (const auto& tex : b.set.textures)
        lo = std::min(lo, tex.resolution()), hi = std::max(hi, tex.resolution());
      p.extra["auto_min_resolution"] = lo, p.extra["auto_max_resolution"] = hi;
    }
    Say(opt, "resolution  " + p.setting);
    t.points.push_back(p);
  }
  return t;
}

Result<TradeOff> VisibilityTradeOff(const Options& opt) {
  REGARD_ASSIGN_OR_RETURN(Shelf s, MakeShelf(opt.quick, scene::Occluder::kFence, "fenced_shelf"));
  TradeOff t;
  t.name = "visibility";
  t.title = "Visibility: exact rays against shadow maps";
  t.cost_unit = "event";
  t.reference = "exact visibility (a ray per eye and texel)";
  t.error_label = "per-texel relative L1 against exact rays";
  t.scene = s.description + "; 256² textures, one thread";
  t.note =
      "Behind a fence most of the error sits at the bars' silhouettes. Shadow maps trade it for speed; "
      "exact rays are the default of regard bake (the reference), shadowmap 64² of the speed-minded "
      "settings; none shows what ignoring occlusion costs in accuracy.";
  hm::BakeOptions o;
  o.resolution = 256;
  o.jobs = 1;
  o.visibility = hm::Visibility::kExact;
  Say(opt, "visibility  exact (reference)");
  REGARD_ASSIGN_OR_RETURN(Baked ref, Bake(s, o));
  Point e;
  e.setting = "exact";
  e.seconds = PerEvent(ref, s);
  e.error = 0;
  e.is_default = true;
  e.extra["rays_per_event"] =
      static_cast<double>(ref.stats.visibility_rays) / static_cast<double>(s.looks.size());
  t.points.push_back(e);
  std::vector<int> maps = opt.quick ? std::vector<int>{16, 32, 64} : std::vector<int>{16, 32, 64, 128};
  for (int m : maps) {
    o.visibility = hm::Visibility::kShadowMap;
    o.shadow_map_resolution = m;
    REGARD_ASSIGN_OR_RETURN(Baked b, Bake(s, o));
    Point p;
    p.setting = "shadowmap " + std::to_string(m) + "²";
    p.seconds = PerEvent(b, s);
    p.error = RelativeL1(ref.set, b.set);
    p.extra["rays_per_event"] = static_cast<double>(b.stats.shadow_rays + b.stats.visibility_rays) /
                                static_cast<double>(s.looks.size());
    Say(opt, "visibility  " + p.setting);
    t.points.push_back(p);
  }
  o.visibility = hm::Visibility::kNone;
  REGARD_ASSIGN_OR_RETURN(Baked none, Bake(s, o));
  Point n;
  n.setting = "none";
  n.seconds = PerEvent(none, s);
  n.error = RelativeL1(ref.set, none.set);
  Say(opt, "visibility  none");
  t.points.push_back(n);
  t.log_error = false;  // exact's error is 0
  return t;
}

Result<TradeOff> Cutoff(const Options& opt) {
  REGARD_ASSIGN_OR_RETURN(Shelf s, MakeShelf(opt.quick, scene::Occluder::kNone, "shelf"));
  TradeOff t;
  t.name = "cutoff";
  t.title = "The Gaussian's cut-off k·σ";
  t.cost_unit = "event";
  t.reference = "k = 5 (mass beyond: e^(−12.5) = 4e-6)";
  t.error_label = "share of the attention dropped, against k = 5";
  t.scene = s.description + "; 256² textures, visibility none, one thread";
  t.note =
      "Nothing is painted beyond k·σ: the work grows with k², the mass dropped falls as e^(−k²/2) on a flat "
      "surface. The default k = 3 drops 1.1 %.";
  hm::BakeOptions o;
  o.resolution = 256;
  o.jobs = 1;
  o.visibility = hm::Visibility::kNone;
  o.model.cutoff_sigmas = 5;
  REGARD_ASSIGN_OR_RETURN(Baked ref, Bake(s, o));
  double total_ref = 0;
  for (const auto& tex : ref.set.textures) total_ref += tex.Sum();
  for (double k : {1.5, 2.0, 2.5, 3.0, 4.0}) {
    o.model.cutoff_sigmas = k;
    REGARD_ASSIGN_OR_RETURN(Baked b, Bake(s, o));
    double total = 0;
    for (const auto& tex : b.set.textures) total += tex.Sum();
    Point p;
    char label[32];
    std::snprintf(label, sizeof label, "k = %g", k);
    p.setting = label;
    p.seconds = PerEvent(b, s);
    p.error = total_ref > 0 ? 1 - total / total_ref : 0;
    p.extra["planar_dropped"] = o.model.DroppedMass();
    p.is_default = k == 3.0;
    Say(opt, "cutoff      " + p.setting);
    t.points.push_back(p);
  }
  return t;
}

Result<TradeOff> Baker(const Options& opt) {
  REGARD_ASSIGN_OR_RETURN(Shelf s, MakeShelf(opt.quick, scene::Occluder::kFence, "fenced_shelf"));
  TradeOff t;
  t.name = "baker";
  t.title = "Baker: cpu against gl";
  t.cost_unit = "event";
  t.reference = "the cpu baker with exact visibility";
  t.error_label = "per-texel relative L1 against the cpu baker's exact rays";
  t.scene = s.description + "; 256² textures, one cpu thread";
  t.note =
      "The same events on the same scene through both bakers (gl: the paper's GPU procedure on headless "
      "EGL; here on whatever renderer the machine has). cpu is the default: the reference, and the faster "
      "one without a GPU.";
  hm::BakeOptions o;
  o.resolution = 256;
  o.jobs = 1;
  o.visibility = hm::Visibility::kExact;
  REGARD_ASSIGN_OR_RETURN(Baked ref, Bake(s, o));
  Point e;
  e.setting = "cpu exact";
  e.seconds = PerEvent(ref, s);
  e.is_default = true;
  t.points.push_back(e);
  o.visibility = hm::Visibility::kShadowMap;
  REGARD_ASSIGN_OR_RETURN(Baked cs, Bake(s, o));
  Point c;
  c.setting = "cpu shadowmap 64²";
  c.seconds = PerEvent(cs, s);
  c.error = RelativeL1(ref.set, cs.set);
  t.points.push_back(c);
  Say(opt, "baker       cpu");
  auto gl = Bake(s, o, hm::Backend::kGl);
  if (gl.ok()) {
    Point g;
    g.setting = "gl shadowmap 64²";
    g.seconds = PerEvent(*gl, s);
    g.error = RelativeL1(ref.set, gl->set);
    t.points.push_back(g);
    t.scene += "; gl: " + gl->backend;
    Say(opt, "baker       " + gl->backend);
  } else {
    t.scene += "; no gl baker here: " + gl.status().message();
  }
  t.log_error = false;
  return t;
}

// The detectors' presets against the human coders of the Andersson et al. (2017) benchmark: the
// mean fixation kappa over every file and both coders, and the time per sample.
Result<TradeOff> Detectors(const Options& opt) {
  TradeOff t;
  t.name = "detectors";
  t.title = "Fixation detectors and presets against human coders";
  t.cost_unit = "sample";
  t.reference = "the per-sample labels of two human coders (Andersson et al. 2017)";
  t.error_label = "1 − fixation kappa against the coders (pictures and dots weighted alike)";
  t.note =
      "Each preset of regard events on the benchmark's hand-labelled recordings (SMI, 500 Hz; static "
      "pictures and moving dots). tobii-glasses is the studies' default (mobile glasses); on screen "
      "recordings tobii-ivt (pictures) and ivdt-pursuit (moving targets) agree best with the coders.";
  const fs::path root = opt.data_dir / "andersson2017";
  std::vector<fs::path> files;
  std::error_code ec;
  for (const char* kind : {"img", "dots"}) {
    std::vector<fs::path> of_kind;
    for (const auto& e : fs::directory_iterator(root / kind, ec))
      if (e.path().extension() == ".tsv") of_kind.push_back(e.path());
    std::sort(of_kind.begin(), of_kind.end());
    files.insert(files.end(), of_kind.begin(), of_kind.end());  // all of them, quick or not: ~1 s
  }
  if (files.empty())
    return NotFound(root.string() +
                    ": no benchmark recordings (*.tsv under img/ and dots/; set REGARD_DATA_DIR)");
  ingest::IngestOptions io;
  io.mapping_file = opt.mapping_file;
  std::vector<Recording> recordings;
  std::vector<std::vector<fixations::SampleClass>> coders;
  std::vector<int> kind_of;  // 0 pictures (img/), 1 moving dots (dots/)
  std::size_t samples = 0;
  for (const fs::path& f : files) {
    REGARD_ASSIGN_OR_RETURN(Recording r, ingest::ReadRecording(f, io));
    const SampleLabels* l = nullptr;
    for (const SampleLabels& x : r.labels)
      if (x.name == "label") l = &x;
    if (!l)
      return NotFound(f.string() + ": no label column 'label' (the mapping " + opt.mapping_file.string() +
                      ")");
    coders.push_back(fixations::ClassesFromLabels(*l, fixations::AnderssonClasses()));
    kind_of.push_back(f.parent_path().filename() == "dots" ? 1 : 0);
    samples += r.samples.size();
    recordings.push_back(std::move(r));
  }
  t.scene = std::to_string(files.size()) +
            " hand-labelled recordings of the Andersson et al. (2017) benchmark, " + std::to_string(samples) +
            " samples at 500 Hz";
  std::vector<std::string> presets;
  for (const fixations::Preset& p : fixations::Presets()) presets.push_back(p.name);
  presets.push_back("dwell");
  for (const std::string& name : presets) {
    REGARD_ASSIGN_OR_RETURN(fixations::DetectorConfig config,
                            name == "dwell" ? fixations::MakeDetectorConfig("dwell", "", {})
                                            : fixations::MakeDetectorConfig("", name, {}));
    double seconds = 0, kappa[2] = {0, 0};
    int counted[2] = {0, 0};
    for (std::size_t i = 0; i < recordings.size(); ++i) {
      double best = std::numeric_limits<double>::max();
      fixations::Detection d;
      for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        REGARD_ASSIGN_OR_RETURN(d, fixations::Detect(recordings[i], config));
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      seconds += best;
      const double k = fixations::CohensKappa(coders[i], d.labels, fixations::SampleClass::kFixation);
      if (std::isfinite(k)) kappa[kind_of[i]] += k, ++counted[kind_of[i]];
    }
    Point p;
    p.setting = name;
    p.seconds = seconds / static_cast<double>(std::max<std::size_t>(1, samples));
    const double img = counted[0] ? kappa[0] / counted[0] : kNaN,
                 dots = counted[1] ? kappa[1] / counted[1] : kNaN;
    p.extra["fixation_kappa_pictures"] = img;
    p.extra["fixation_kappa_dots"] = dots;
    p.error = 1 - (std::isfinite(img) && std::isfinite(dots) ? (img + dots) / 2
                   : std::isfinite(img)                      ? img
                                                             : dots);
    p.extra["samples_per_s"] = p.seconds > 0 ? 1 / p.seconds : kNaN;
    p.is_default = name == "tobii-glasses";
    Say(opt, "detectors   " + name);
    t.points.push_back(p);
  }
  return t;
}

// The point of regard's methods at distances from 0.5 to 4 m: a poster straight ahead with a
// fence of 2 cm bars every 10 cm 0.3 m in front of it; the eyes (63 mm apart) aim at random points
// of the poster with 0.25° of noise per eye and axis. Truth: the point aimed at.
Result<TradeOff> PointOfRegard(const Options& opt) {
  TradeOff t;
  t.name = "por";
  t.title = "Point of regard: ray casting, vergence and hybrid";
  t.cost_unit = "estimate";
  t.reference = "the point the eyes aimed at (planted)";
  t.error_label = "mean 3D error of the point of regard (m), over distances 0.5–4 m";
  t.note =
      "Ray casting is exact where the ray reaches what the eyes aimed at and wrong by the whole gap where a "
      "fence bar is in the way; vergence needs no scene and its depth error grows with the square of the "
      "distance (the midpoint of skew rays more so); hybrid lets the vergence depth choose among the "
      "surfaces along the ray. raycast is the default (studies of objects in front of the viewer).";
  const std::vector<double> distances = {0.5, 1.0, 2.0, 4.0};
  const std::size_t per = opt.quick ? 300 : 3000;
  t.scene = "a poster at each distance behind a fence of 2 cm bars every 10 cm (0.3 m in front of it); " +
            std::to_string(per) + " looks per distance, 0.25° noise per eye and axis, 63 mm between the eyes";
  struct Method {
    const char* name;
    gaze::PorMethod method;
    gaze::VergenceMethod vergence;
  };
  const Method methods[] = {
      {"raycast", gaze::PorMethod::kRaycast, gaze::VergenceMethod::kProjection},
      {"vergence (midpoint)", gaze::PorMethod::kVergence, gaze::VergenceMethod::kMidpoint},
      {"vergence (projection)", gaze::PorMethod::kVergence, gaze::VergenceMethod::kProjection},
      {"hybrid", gaze::PorMethod::kHybrid, gaze::VergenceMethod::kProjection}};
  std::vector<Point> points(std::size(methods));
  for (std::size_t m = 0; m < points.size(); ++m) points[m].setting = methods[m].name;
  std::vector<double> error_sum(points.size(), 0), seconds(points.size(), 0);
  std::size_t estimates = 0;
  std::mt19937_64 rng(11);
  for (double z : distances) {
    scene::Scene sc;
    scene::AddNode(&sc, scene::Rectangle(6, 6), "poster", Vec3d(0, 1.6, -z));
    for (int b = -20; b <= 20; ++b)
      scene::AddNode(&sc, scene::Rectangle(0.02, 6), "bar " + std::to_string(b),
                     Vec3d(0.1 * b, 1.6, -(z - 0.3)));
    if (z <= 0.35) return Internal("por: the fence would stand behind the eyes");
    REGARD_ASSIGN_OR_RETURN(scene::RayCaster caster, scene::RayCaster::Create(sc));
    std::vector<ViewingEvent> events(per);
    std::vector<Vec3d> truth(per);
    const Vec3d eyes[2] = {Vec3d(-0.0315, 0, 0), Vec3d(0.0315, 0, 0)};
    const double noise = glm::radians(0.25);
    for (std::size_t i = 0; i < per; ++i) {
      ViewingEvent& e = events[i];
      e.world_from_head = Rigid3d{Quatd(1, 0, 0, 0), Vec3d(0, 1.6, 0)};
      const Vec3d target(Uniform(rng, -0.3, 0.3), Uniform(rng, -0.3, 0.3), -z);  // head frame
      truth[i] = target + Vec3d(0, 1.6, 0);
      for (int k = 0; k < 2; ++k) {
        const Vec3d d = glm::normalize(target - eyes[k]);
        // Noise: small rotations about the head's x and y axes.
        const glm::dquat q = glm::angleAxis(Normal(rng, noise), Vec3d(1, 0, 0)) *
                             glm::angleAxis(Normal(rng, noise), Vec3d(0, 1, 0));
        e.eye_origin[static_cast<std::size_t>(k)] = eyes[k];
        e.eye_direction[static_cast<std::size_t>(k)] = glm::normalize(q * d);
      }
      e.direction = glm::normalize(e.eye_direction[0] + e.eye_direction[1]);
      e.duration = FromMilliseconds(200);
    }
    gaze::SceneView view{&sc, nullptr, &caster, {}};
    for (std::size_t m = 0; m < points.size(); ++m) {
      gaze::PorOptions o;
      o.method = methods[m].method;
      o.vergence.method = methods[m].vergence;
      double best = std::numeric_limits<double>::max();
      std::vector<ViewingEvent> out;
      for (int rep = 0; rep < 3; ++rep) {
        out = events;
        const auto t0 = std::chrono::steady_clock::now();
        gaze::LocateEvents(&out, methods[m].method == gaze::PorMethod::kVergence ? nullptr : &view, o);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      seconds[m] += best;
      double sum = 0;
      std::size_t located = 0;
      for (std::size_t i = 0; i < per; ++i)
        if (out[i].point_of_regard) sum += glm::distance(*out[i].point_of_regard, truth[i]), ++located;
      const double mean = located ? sum / static_cast<double>(located) : kNaN;
      char key[32];
      std::snprintf(key, sizeof key, "error_m_at_%gm", z);
      points[m].extra[key] = mean;
      std::snprintf(key, sizeof key, "located_at_%gm", z);
      points[m].extra[key] = static_cast<double>(located) / static_cast<double>(per);
      error_sum[m] += mean;
    }
    estimates += per;
    Say(opt, "por         " + std::to_string(z).substr(0, 3) + " m");
  }
  for (std::size_t m = 0; m < points.size(); ++m) {
    points[m].seconds = seconds[m] / static_cast<double>(estimates);
    points[m].error = error_sum[m] / static_cast<double>(distances.size());
    points[m].is_default = methods[m].method == gaze::PorMethod::kRaycast;
  }
  t.points = points;
  return t;
}

// Dwell mode (every sample an event) against fixation mode (the studies' default detector) on a
// simulated study with planted fixations: what each costs to bake per second of recording, its
// latency, and how well each map's per-object attention follows the planted dwell.
Result<TradeOff> DwellMode(const Options& opt) {
  TradeOff t;
  t.name = "dwell";
  t.title = "Dwell mode against fixation mode";
  t.cost_unit = "second of recording";
  t.reference = "the planted fixation time per product (the simulator's truth)";
  t.error_label = "1 − CC of the attention per product (over its surface) against the planted dwell";
  t.note =
      "Dwell mode (the paper's section 6.5) bakes every sample as an event of one sample period: no "
      "detector, a latency of one sample, and every saccade and drift painted too. Fixation mode (the "
      "default) bakes a few events per second.";
  const fs::path dir =
      fs::temp_directory_path() / ("regard_tradeoffs_dwell" + std::string(opt.quick ? "_quick" : ""));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) return IoError(dir.string() + ": cannot create the folder: " + ec.message());
  scene::SupermarketOptions so;
  so.bays = 1, so.products = 20, so.label_resolution = 32, so.seed = 5;
  REGARD_RETURN_IF_ERROR(scene::WriteSupermarket(so, (dir / "shelf.glb").string()).status());
  studies::StudySimulationOptions sim;
  sim.seed = 5;
  sim.calibrate = false;
  sim.duration_s = opt.quick ? 10 : 30;
  for (studies::SimulatedGroup& g : sim.groups) g.participants = opt.quick ? 1 : 2;
  REGARD_ASSIGN_OR_RETURN(
      studies::SimulatedStudy planted,
      studies::SimulateStudy((dir / "shelf.glb").string(), (dir / "study").string(), sim));
  std::map<std::string, double> truth;
  double recorded_s = 0;
  for (const auto& p : planted.participants) {
    for (const auto& [node, s_] : p.dwell_s) truth[node] += s_;
    recorded_s += sim.duration_s;
  }
  t.scene = std::to_string(planted.participants.size()) + " simulated shoppers × " +
            std::to_string(static_cast<int>(sim.duration_s)) +
            " s at 100 Hz on a 20-product shelf (Tobii Glasses 3 "
            "recordings with head poses)";
  struct Mode {
    const char* name;
    const char* method;
    const char* preset;
  };
  std::vector<hm::AttentionSet> maps;
  for (const Mode& m : {Mode{"fixations (tobii-glasses)", "", "tobii-glasses"}, Mode{"dwell", "dwell", ""}}) {
    REGARD_ASSIGN_OR_RETURN(studies::Study study, studies::LoadStudy(planted.study_file));
    study.pipeline.fixation_method = m.method;
    study.pipeline.fixation_preset = m.preset;
    REGARD_ASSIGN_OR_RETURN(study.pipeline.detector, fixations::MakeDetectorConfig(m.method, m.preset, {}));
    study.renders = false;
    studies::RunOptions ro;
    ro.out = (dir / m.method).string() + (m.method[0] ? "" : "fixations");
    ro.strict = true;
    ro.jobs = 1;
    REGARD_ASSIGN_OR_RETURN(studies::RunSummary run, studies::RunStudy(study, ro));
    // The participants' events with their points of regard, baked here so the bake alone is timed.
    std::vector<ViewingEvent> events;
    for (const studies::Participant& p : study.participants) {
      REGARD_ASSIGN_OR_RETURN(std::vector<ViewingEvent> e,
                              ReadEventsTsv(fs::path(ro.out) / "participants" / p.id / "por.tsv"));
      events.insert(events.end(), e.begin(), e.end());
    }
    REGARD_ASSIGN_OR_RETURN(scene::Scene sc, scene::LoadScene(study.scene));
    scene::TargetOptions to;
    to.patterns = study.targets;
    REGARD_ASSIGN_OR_RETURN(scene::TargetSet targets, scene::SelectTargets(sc, to));
    REGARD_ASSIGN_OR_RETURN(scene::RayCaster caster, scene::RayCaster::Create(sc));
    hm::BakeOptions bo = study.pipeline.bake;
    bo.jobs = 1;
    REGARD_ASSIGN_OR_RETURN(hm::CpuBaker baker, hm::CpuBaker::Create(sc, targets, &caster, nullptr, bo));
    hm::AttentionSet set;
    double best = std::numeric_limits<double>::max();
    for (int rep = 0; rep < 3; ++rep) {
      hm::AttentionSet one;
      const auto t0 = std::chrono::steady_clock::now();
      baker.Bake(events, &one);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (rep == 0) set = std::move(one);
    }
    // Per product, the attention mass over its surface (texel sums times the texel's area:
    // resolutions differ between targets under the automatic policy).
    std::vector<double> measured, planted_dwell;
    for (std::size_t i = 0; i < targets.targets.size(); ++i) {
      const scene::Mesh& mesh = sc.meshes[static_cast<std::size_t>(targets.targets[i].mesh)];
      measured.push_back(set.textures[i].Sum() *
                         hm::TexelArea(mesh, set.textures[i].resolution(), bo.uv_set));
      planted_dwell.push_back(truth.count(targets.targets[i].name) ? truth[targets.targets[i].name] : 0.0);
    }
    const studies::Similarity sim_objects = studies::CompareMaps(planted_dwell, measured);
    std::size_t baked = 0;
    double latency = 0;
    for (const ViewingEvent& e : events)
      if (e.point_of_regard) ++baked, latency += e.duration_s();
    Point p;
    p.setting = m.name;
    p.seconds = best / recorded_s;
    p.error = 1 - sim_objects.cc;
    p.is_default = m.preset[0] != 0;
    p.extra["events_per_s_of_recording"] = static_cast<double>(baked) / recorded_s;
    p.extra["mean_event_s"] = baked ? latency / static_cast<double>(baked) : kNaN;
    p.extra["objects_cc"] = sim_objects.cc;
    p.extra["objects_sim"] = sim_objects.sim;
    Say(opt, "dwell       " + p.setting);
    t.points.push_back(p);
    maps.push_back(std::move(set));
  }
  // The two maps against each other, texel by texel.
  std::vector<double> a, b;
  for (std::size_t i = 0; i < maps[0].textures.size(); ++i) {
    for (float v : maps[0].textures[i].ToFloat()) a.push_back(v);
    for (float v : maps[1].textures[i].ToFloat()) b.push_back(v);
  }
  const studies::Similarity between = studies::CompareMaps(a, b);
  for (Point& p : t.points)
    p.extra["texels_cc_between_modes"] = between.cc, p.extra["texels_sim_between_modes"] = between.sim;
  t.log_error = false;
  return t;
}

// How the cost per event grows with the scene: shelves of more triangles (the same 200 products,
// subdivided) or more products (the least detail), each baked with shadow maps at the automatic
// resolution on one thread.
Result<TradeOff> SceneGrowth(const Options& opt, bool triangles) {
  TradeOff t;
  t.name = triangles ? "triangles" : "targets";
  t.title = triangles ? "Time per event against the scene's triangles"
                      : "Time per event against the number of targets";
  t.cost_unit = "event";
  t.reference = "—";
  t.error_label = "—";
  t.x_key = triangles ? "triangles" : "targets";
  t.x_label =
      triangles ? "triangles in the scene (200 products)" : "targets (products on the shelf, least detail)";
  const std::size_t looks = opt.quick ? 60 : 300;
  t.scene = "synthetic shelves; " + std::to_string(looks) +
            " simulated fixations each; shadow maps 64², automatic resolution, one thread";
  t.note =
      triangles
          ? "The depth maps' rays go through Embree's BVH: their cost grows with the log of the triangles, "
            "while the texels painted per event stay the same."
          : "Only the targets within the Gaussian's reach are visited per event, so the time per event "
            "grows little with the number of targets; memory grows with the attended area.";
  struct Size {
    int products;
    std::size_t triangles;
  };
  std::vector<Size> sizes;
  if (triangles)
    for (std::size_t n : opt.quick ? std::vector<std::size_t>{20'000, 100'000}
                                   : std::vector<std::size_t>{100'000, 400'000, 1'600'000, 5'000'000})
      sizes.push_back({opt.quick ? 40 : 200, n});
  else
    for (int n : opt.quick ? std::vector<int>{10, 65} : std::vector<int>{10, 50, 200, 1000, 2000})
      sizes.push_back({n, 0});
  const fs::path dir = fs::temp_directory_path() / "regard_tradeoffs";
  std::error_code ec;
  fs::create_directories(dir, ec);
  for (const Size& z : sizes) {
    scene::SupermarketOptions o;
    o.products = z.products;
    o.bays = std::max(1, (z.products + 49) / 50);
    o.triangles = z.triangles;
    o.label_resolution = 32;
    const std::string path =
        (dir / ("growth_" + std::to_string(z.products) + "_" + std::to_string(z.triangles) + ".glb"))
            .string();
    REGARD_ASSIGN_OR_RETURN(scene::SupermarketInfo info, scene::WriteSupermarket(o, path));
    Shelf s;
    double bvh_s = 0;
    REGARD_RETURN_IF_ERROR(LoadShelf(path, looks, &s));
    bvh_s = s.caster_build_s;
    hm::BakeOptions bo;
    bo.visibility = hm::Visibility::kShadowMap;
    bo.resolution = 0;
    bo.jobs = 1;
    REGARD_ASSIGN_OR_RETURN(Baked b, Bake(s, bo));
    Point p;
    char label[64];
    if (info.triangles >= 10'000)
      std::snprintf(label, sizeof label, "%zu k triangles, %d targets", (info.triangles + 500) / 1000,
                    info.products);
    else
      std::snprintf(label, sizeof label, "%zu triangles, %d targets", info.triangles, info.products);
    p.setting = label;
    p.seconds = PerEvent(b, s);
    p.extra["triangles"] = static_cast<double>(info.triangles);
    p.extra["targets"] = info.products;
    p.extra["ray_caster_build_s"] = bvh_s;
    p.extra["texture_mb"] = TextureMb(b.set);
    p.extra["surface_mb"] = static_cast<double>(b.surface_bytes) / 1e6;
    p.extra["shadow_rays_per_event"] = static_cast<double>(b.stats.shadow_rays) /
                                       static_cast<double>(std::max<std::size_t>(1, s.looks.size()));
    p.is_default = t.points.empty();
    Say(opt, t.name + "   " + p.setting);
    t.points.push_back(p);
    fs::remove(path, ec);
  }
  return t;
}

// What the automatic choices save ("model no more than a scene needs"): textures sized per target
// from its surface and σ, blocks allocated on first touch, and only the blocks within the Gaussian's
// reach visited — against a fixed 1024² for every target, baked the paper's way (every texel of
// each target in reach, per event) and culled. Memory: the blocks allocated, what storing every
// texel would hold (computed, not allocated), and the texel surfaces as measured (the synthetic
// products share five meshes) and as they would be with a mesh per target (computed).
Result<TradeOff> Savings(const Options& opt, bool large) {
  const int products = large ? (opt.quick ? 100 : 2000) : (opt.quick ? 12 : 200);
  const std::size_t looks = opt.quick ? 40 : 300;
  const int fixed = opt.quick ? 512 : 1024;  // quick: a CI check, a quarter of the texels
  const std::string fixed_name = std::to_string(fixed) + "²";
  TradeOff t;
  t.name = large ? "savings-large" : "savings";
  t.title = "What the automatic choices save, " + std::to_string(products) + " targets";
  t.cost_unit = "event";
  t.reference = fixed_name + " for every target";
  t.error_label = "relative L1 of the texture looked up bilinearly, against " + fixed_name;
  t.note =
      "The automatic resolution with blocks on first touch and culling by the Gaussian's reach is the "
      "default; a fixed " +
      fixed_name +
      " costs more time per event and, stored whole, memory in proportion to the "
      "targets, not to the attended area.";
  const fs::path dir = fs::temp_directory_path() / "regard_tradeoffs";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return IoError(dir.string() + ": cannot create the folder: " + ec.message());
  scene::SupermarketOptions so;
  so.products = products;
  so.bays = std::max(1, (products + 49) / 50);
  so.label_resolution = 32;
  const std::string path = (dir / ("savings_" + std::to_string(products) + ".glb")).string();
  REGARD_ASSIGN_OR_RETURN(scene::SupermarketInfo info, scene::WriteSupermarket(so, path));
  Shelf s;
  const Status loaded = LoadShelf(path, looks, &s);
  fs::remove(path, ec);
  REGARD_RETURN_IF_ERROR(loaded);
  t.scene = "synthetic shelf: " + std::to_string(info.products) + " products, " +
            std::to_string(info.triangles) + " triangles; " + std::to_string(s.looks.size()) +
            " simulated fixations from 0.8–1.6 m; shadow maps 64², one thread";
  struct Setting {
    std::string label;
    int resolution;
    bool whole_uv_space;
  };
  // The first is the reference: the paper's procedure bakes the same texels with more work.
  const Setting settings[] = {{fixed_name + ", culled by the Gaussian's reach", fixed, false},
                              {fixed_name + ", every texel of each target in reach", fixed, true},
                              {"automatic, culled (default)", 0, false}};
  std::optional<Baked> reference;
  for (const Setting& st : settings) {
    hm::BakeOptions bo;
    bo.visibility = hm::Visibility::kShadowMap;
    bo.resolution = st.resolution;
    bo.whole_uv_space = st.whole_uv_space;
    bo.jobs = 1;
    REGARD_ASSIGN_OR_RETURN(Baked b, Bake(s, bo));
    double dense = 0;  // every texel of every target stored, in double
    for (const hm::AttentionTexture& tex : b.set.textures)
      dense += static_cast<double>(tex.resolution()) * tex.resolution() * sizeof(double);
    Point p;
    p.setting = st.label;
    p.seconds = PerEvent(b, s);
    p.is_default = st.resolution == 0;
    if (!reference) reference = b;
    p.error = ReconstructionL1(*reference, b);
    p.extra["texture_mb"] = TextureMb(b.set);
    p.extra["dense_texture_mb"] = dense / 1e6;
    p.extra["surface_mb"] = static_cast<double>(b.surface_bytes) / 1e6;
    p.extra["unshared_surface_mb"] = static_cast<double>(b.unshared_surface_bytes) / 1e6;
    p.extra["texel_updates_per_event"] = static_cast<double>(b.stats.texel_updates) /
                                         static_cast<double>(std::max<std::size_t>(1, s.looks.size()));
    Say(opt, t.name + "   " + p.setting);
    t.points.push_back(p);
  }
  t.log_error = false;
  return t;
}

Result<TradeOff> SavingsSupermarket(const Options& opt) { return Savings(opt, false); }
Result<TradeOff> SavingsLarge(const Options& opt) { return Savings(opt, true); }

Result<TradeOff> Triangles(const Options& opt) { return SceneGrowth(opt, true); }
Result<TradeOff> Targets(const Options& opt) { return SceneGrowth(opt, false); }

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\n' || s.back() == '\t')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}

}  // namespace

std::string Machine::Describe() const {
  char mem[32];
  std::snprintf(mem, sizeof mem, "%.0f GB", memory_gb);
  return cpu + ", " + std::to_string(cores) + " cores, " + mem + ", " + os +
         (gl_renderer.empty() ? "" : "; OpenGL: " + gl_renderer);
}

Machine DescribeMachine() {
  Machine m;
  m.cores = static_cast<int>(std::thread::hardware_concurrency());
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      m.cpu = Trim(line.substr(line.find(':') + 1));
      break;
    }
  std::ifstream mem("/proc/meminfo");
  while (std::getline(mem, line))
    if (line.rfind("MemTotal:", 0) == 0) {
      m.memory_gb = std::stod(line.substr(9)) / 1024.0 / 1024.0;
      break;
    }
  utsname u{};
  if (uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release;
  std::ifstream os("/etc/os-release");
  while (std::getline(os, line))
    if (line.rfind("PRETTY_NAME=", 0) == 0) {
      std::string name = line.substr(12);
      name.erase(std::remove(name.begin(), name.end(), '"'), name.end());
      m.os = name;
    }
  // The OpenGL renderer: a gl baker over a one-rectangle scene says which.
  scene::Scene s;
  scene::AddNode(&s, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  scene::TargetOptions to;
  auto targets = scene::SelectTargets(s, to);
  hm::BakeOptions o;
  o.visibility = hm::Visibility::kShadowMap;
  if (targets.ok())
    if (auto b = hm::MakeBaker(hm::Backend::kGl, s, *targets, nullptr, nullptr, o); b.ok()) {
      m.gl_renderer = (*b)->backend();
      if (m.gl_renderer.rfind("gl (", 0) == 0)
        m.gl_renderer = m.gl_renderer.substr(4, m.gl_renderer.size() - 5);
    }
  return m;
}

fs::path DefaultDataDir() {
  if (const char* env = std::getenv("REGARD_DATA_DIR"); env && *env) return env;
  return fs::path(REGARD_SOURCE_DIR) / ".." / "shared" / "data";
}

fs::path DefaultMappingFile() {
  return fs::path(REGARD_SOURCE_DIR) / "bench" / "data" / "andersson2017.format.yaml";
}

std::vector<std::string> Names() {
  return {"resolution", "visibility", "cutoff",  "baker",   "detectors",    "por",
          "dwell",      "triangles",  "targets", "savings", "savings-large"};
}

void MarkPareto(TradeOff* t) {
  for (Point& p : t->points) {
    p.pareto = true;
    for (const Point& q : t->points)
      if (&q != &p && q.seconds <= p.seconds && q.error <= p.error &&
          (q.seconds < p.seconds || q.error < p.error))
        p.pareto = false;
  }
}

Result<std::vector<TradeOff>> RunTradeOffs(const Options& options) {
  const std::vector<std::string> names = Names();
  for (const std::string& n : options.only)
    if (std::find(names.begin(), names.end(), n) == names.end()) {
      std::string all;
      for (const std::string& k : names) all += (all.empty() ? "" : ", ") + k;
      return InvalidArgument("no trade-off '" + n + "' (expected one of: " + all + ")");
    }
  auto wanted = [&](const std::string& n) {
    return options.only.empty() ||
           std::find(options.only.begin(), options.only.end(), n) != options.only.end();
  };
  std::vector<TradeOff> out;
  using Fn = Result<TradeOff> (*)(const Options&);
  const std::pair<const char*, Fn> all[] = {{"resolution", &Resolution},
                                            {"visibility", &VisibilityTradeOff},
                                            {"cutoff", &Cutoff},
                                            {"baker", &Baker},
                                            {"detectors", &Detectors},
                                            {"por", &PointOfRegard},
                                            {"dwell", &DwellMode},
                                            {"triangles", &Triangles},
                                            {"targets", &Targets},
                                            {"savings", &SavingsSupermarket},
                                            {"savings-large", &SavingsLarge}};
  for (const auto& [name, fn] : all) {
    if (!wanted(name)) continue;
    auto made = fn(options);
    if (!made.ok() && options.only.empty() && std::string(name) == "detectors" &&
        made.status().code() == StatusCode::kNotFound) {
      Say(options, "detectors   left out: " + made.status().message());
      continue;
    }
    if (!made.ok()) return made.status();
    TradeOff t = std::move(*made);
    const auto d =
        std::find_if(t.points.begin(), t.points.end(), [](const Point& p) { return p.is_default; });
    const double base = d != t.points.end() ? d->seconds : t.points.front().seconds;
    for (Point& p : t.points) p.relative_cost = base > 0 ? p.seconds / base : 0;
    if (t.log_error)
      t.log_error = std::all_of(t.points.begin(), t.points.end(), [](const Point& p) { return p.error > 0; });
    if (t.x_key.empty()) MarkPareto(&t);
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace regard::tradeoffs
