// The glTF document behind a Scene (internal to the scene layer: tinygltf stays out of public
// headers). Images are kept as the file's bytes (undecoded), so writing the document back leaves
// them as they were.
#pragma once

#include <tiny_gltf.h>

#include "regard/scene/scene.h"

namespace regard::scene {

struct Document {
  tinygltf::Model model;
};

}  // namespace regard::scene
