// The renderer's CPU morph path: one primitive's positions and normals blended on the CPU into
// an interleaved vertex array (x y z nx ny nz per vertex) that AvatarRenderer uploads with
// glBufferSubData into a dynamic VBO.
//
// Why: on a software OpenGL (Mesa llvmpipe/softpipe) the vertex shader runs on the CPU too, and
// the GPU path's per-vertex loop over every active target (two texelFetch per target, for all
// vertices, moved or not) costs more than blending here, where facial targets are sparse: only
// the vertices a target moves are stored (like avatar::MorphBlender, with normals added), so a
// frame costs a copy of the rest pose plus the moved vertices of the non-zero channels.
//
// Immutable after construction except for the "last weights" memo; blend() does not allocate
// once `out` has its size. Thread safety: none (used from the renderer's GL thread).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "avatar/model/avatar_model.h"

namespace mimic::render {

class PrimitiveMorpher {
 public:
  explicit PrimitiveMorpher(const avatar::Primitive& p);

  size_t vertexCount() const { return rest_.size() / 6; }
  // Stored (vertex, target) entries whose position or normal delta is not zero.
  size_t storedEntries() const { return vertex_.size(); }
  // The rest pose, interleaved (6 floats per vertex).
  const std::vector<float>& rest() const { return rest_; }

  // Writes rest + sum_t w_t * delta_t into `out` (resized to 6 * vertexCount()), `weights`
  // indexed like AvatarModel::channels (missing entries count as 0). Returns false, leaving
  // `out` untouched, when this primitive's target weights equal those of the last call that
  // wrote it (nothing to upload).
  bool blend(std::span<const float> weights, std::vector<float>& out);

 private:
  struct Target {
    int channel;
    uint32_t begin, end;  // range in vertex_ / deltas_
  };
  std::vector<float> rest_;        // 6 per vertex
  std::vector<Target> targets_;
  std::vector<uint32_t> vertex_;   // vertex of each stored entry
  std::vector<float> deltas_;      // 6 per stored entry (position, normal)
  std::vector<float> lastWeights_;  // per target, as of the last blend that wrote
  bool firstBlend_ = true;
};

}  // namespace mimic::render
