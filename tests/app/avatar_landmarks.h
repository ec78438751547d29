// Ground truth made with the avatar itself: the 68 landmark vertices of an avatar (with the
// weighted morph deltas of `weights`) projected with the renderer's camera and head rotation of
// its last render, as the tracker would report them for that render.
#pragma once

#include <array>
#include <span>

#include "analysis/aam/shape_alignment.h"
#include "avatar/model/avatar_model.h"
#include "render/gl/avatar_renderer.h"

namespace mimic::testing {

inline analysis::Shape68 projectedLandmarks(const avatar::AvatarModel& model,
                                              const render::AvatarRenderer& renderer,
                                              std::span<const float> weights) {
  analysis::Shape68 out = analysis::zeroShape68();
  for (int i = 0; i < analysis::kNumLandmarks; ++i) {
    const avatar::VertexRef& v = model.landmarks[i];
    const avatar::Primitive& p = model.meshes[v.mesh].primitives[v.primitive];
    std::array<float, 3> local = {p.positions[3 * v.vertex], p.positions[3 * v.vertex + 1],
                                  p.positions[3 * v.vertex + 2]};
    for (const avatar::MorphTarget& t : p.targets)
      for (int k = 0; k < 3; ++k) local[k] += weights[t.channel] * t.positionDelta[3 * v.vertex + k];
    const avatar::Node* node = model.nodeOfMesh(v.mesh);
    const std::array<float, 3> world = node ? avatar::transformPoint(node->world, local) : local;
    const auto px = renderer.project(world);
    out[i] = {px[0], px[1]};
  }
  return out;
}

}  // namespace mimic::testing
