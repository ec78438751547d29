// Loads any glTF 2.0 file (.glb or .gltf) into an AvatarModel with tinygltf.
//
// Handled: meshes (triangle primitives; POSITION, NORMAL, TEXCOORD_0, COLOR_0 in any component
// type, normalised or not, sparse or not), the node hierarchy of the default scene, materials
// (base colour factor and texture, alpha mode, double-sided), morph targets with names from
// mesh.extras.targetNames mapped to ARKit channels, and the extras "mimic_ibug68" landmark list.
// Extensions: KHR_mesh_quantization (read through the generic accessor path),
// EXT_meshopt_compression (decoded with meshoptimizer, see meshopt_decode.h). KHR_texture_basisu
// textures cannot be decoded: they are dropped with a warning and the material keeps its colour
// factor. Skins and animations are ignored with a warning (meshes are drawn in bind pose).
// Any other extension listed in extensionsRequired fails the load with a message naming it.
//
// Errors name the file and what is wrong. Thread safety: re-entrant (no shared state).
#pragma once

#include <string>

#include "avatar/model/avatar_model.h"
#include "core/error.h"

namespace mimic::avatar {

core::Result<AvatarModel> loadGltf(const std::string& path);

}  // namespace mimic::avatar
