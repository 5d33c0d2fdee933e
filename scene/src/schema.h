// A type check of the glTF JSON against the parts of the glTF 2.0 schema regard reads: tinygltf
// skips properties of the wrong type silently (a "primitives" object instead of an array loads as a
// mesh without primitives), so each one is an error here, named by its JSON path.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "regard/core/status.h"

namespace regard::scene {

// Checks the parsed JSON of a .gltf file, or of a .glb file's JSON chunk. `file` names the file in
// errors. Indices (of nodes, accessors, ...) must fit tinygltf's int, sizes (byte lengths, offsets,
// counts) 2^53.
Status CheckGltfSchema(const nlohmann::json& doc, const std::string& file);

}  // namespace regard::scene
