// The one way src/avatar/model reads a glTF file into a tinygltf::Model: the avatar loader
// (gltf_loader.h) and export-gltf's document loader (gltf_animation.h) both read through it.
//
// Reads `path` (.glb, or .gltf with its resources beside it), decodes EXT_meshopt_compression
// first when a .glb uses it (meshopt_decode.h: tinygltf cannot read compressed views), and
// loads it with the caller's TinyGLTF (its image loader decides what happens to images).
// Errors name the file: "<path>: cannot open the file", "<path>: the file is empty",
// "<path>: not a loadable glTF file: <tinygltf's reason, on one line>" (tinygltf throws on some
// malformed files: caught, its message the reason). Thread safety: re-entrant.
#pragma once

#include <tiny_gltf.h>

#include <string>

#include "core/error.h"

namespace mimic::avatar {

// tinygltf's warnings, if any, go to `warn`.
core::Result<void> readGltfFile(const std::string& path, tinygltf::TinyGLTF& gltf,
                                tinygltf::Model& model, std::string* warn = nullptr);

}  // namespace mimic::avatar
