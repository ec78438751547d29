#include "avatar/model/avatar_model.h"

#include <algorithm>
#include <limits>

#include "avatar/model/arkit_names.h"

namespace mimic::avatar {

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  return r;
}

std::array<float, 3> transformPoint(const Mat4& m, const std::array<float, 3>& p) {
  return {m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12],
          m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13],
          m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14]};
}

std::optional<int> AvatarModel::findChannel(const std::string& name) const {
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i].name == name || channels[i].arkit == name) return static_cast<int>(i);
  if (auto arkit = canonicalArkitName(name))
    for (size_t i = 0; i < channels.size(); ++i)
      if (channels[i].arkit == *arkit) return static_cast<int>(i);
  return std::nullopt;
}

namespace {
Bounds boundsOf(const AvatarModel& m, bool onlyMorphed) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  Bounds b{{kInf, kInf, kInf}, {-kInf, -kInf, -kInf}};
  bool any = false;
  for (const Node& node : m.nodes) {
    if (node.mesh < 0) continue;
    for (const Primitive& p : m.meshes[node.mesh].primitives) {
      if (onlyMorphed && p.targets.empty()) continue;
      for (size_t v = 0; v < p.vertexCount(); ++v) {
        auto w = transformPoint(node.world, {p.positions[3 * v], p.positions[3 * v + 1],
                                             p.positions[3 * v + 2]});
        for (int k = 0; k < 3; ++k) {
          b.min[k] = std::min(b.min[k], w[k]);
          b.max[k] = std::max(b.max[k], w[k]);
        }
        any = true;
      }
    }
  }
  if (!any) return onlyMorphed ? boundsOf(m, false) : Bounds{};
  return b;
}
}  // namespace

Bounds AvatarModel::bounds() const { return boundsOf(*this, false); }
Bounds AvatarModel::morphedMeshBounds() const { return boundsOf(*this, true); }

std::array<float, 3> AvatarModel::worldPosition(const VertexRef& v) const {
  const Primitive& p = meshes.at(v.mesh).primitives.at(v.primitive);
  std::array<float, 3> local = {p.positions.at(3 * v.vertex), p.positions[3 * v.vertex + 1],
                                p.positions[3 * v.vertex + 2]};
  const Node* node = nodeOfMesh(v.mesh);
  return node ? transformPoint(node->world, local) : local;
}

const Node* AvatarModel::nodeOfMesh(int mesh) const {
  for (const Node& n : nodes)
    if (n.mesh == mesh) return &n;
  return nullptr;
}

size_t AvatarModel::vertexCount() const {
  size_t n = 0;
  for (const Mesh& m : meshes)
    for (const Primitive& p : m.primitives) n += p.vertexCount();
  return n;
}

}  // namespace mimic::avatar
