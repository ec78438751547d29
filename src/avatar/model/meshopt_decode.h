// EXT_meshopt_compression support: rewrites a GLB whose buffer views are meshopt-compressed
// into an equivalent plain GLB (decoded data appended to the binary chunk, the extension and
// its fallback buffers removed), so that tinygltf can load it.
//
// Uses meshoptimizer's meshopt_decodeVertexBuffer / meshopt_decodeIndexBuffer /
// meshopt_decodeIndexSequence and the OCTAHEDRAL / QUATERNION / EXPONENTIAL filters, as the
// extension's specification prescribes. Thread safety: pure function.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"

namespace mimic::avatar {

// True when `glb` is a binary glTF whose JSON uses EXT_meshopt_compression.
bool glbUsesMeshopt(const std::vector<uint8_t>& glb);

// The decoded GLB. `path` only names the file in error messages.
core::Result<std::vector<uint8_t>> decodeMeshoptGlb(const std::vector<uint8_t>& glb,
                                                    const std::string& path);

}  // namespace mimic::avatar
