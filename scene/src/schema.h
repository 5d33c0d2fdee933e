// A type check of the glTF JSON against the parts of the glTF 2.0 schema regard reads: tinygltf
// skips properties of the wrong type silently (a "primitives" object instead of an array loads as a
// mesh without primitives), so each one is an error here, named by its JSON path.
#pragma once

#include <string>

#include "regard/core/status.h"

namespace regard::scene {

// Checks the JSON of a .gltf file, or of a .glb file's JSON chunk. `file` names the file in errors.
Status CheckGltfSchema(const std::string& file);

}  // namespace regard::scene
