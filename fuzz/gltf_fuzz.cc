// The glTF loader on arbitrary bytes (.gltf text or .glb, told apart by content), then what every
// command does next: select the targets and check their UVs.
#include <cstdint>

#include "common.h"
#include "regard/scene/scene.h"
#include "regard/scene/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = regard::fuzz::WriteInput("input.gltf", data, size);
  auto s = regard::scene::LoadScene(path.string());
  if (!s.ok()) return 0;
  (void)s->triangle_count();
  auto t = regard::scene::SelectTargets(*s, {});
  if (!t.ok()) return 0;
  regard::scene::UvCheckOptions uo;
  uo.resolution = 64;
  for (const regard::scene::Target& target : t->targets)
    (void)regard::scene::CheckUvs(s->meshes[static_cast<std::size_t>(target.mesh)], uo, nullptr);
  return 0;
}
