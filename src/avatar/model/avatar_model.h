// An avatar as the renderer and the retargeting need it: triangle meshes in a node hierarchy,
// materials with optional base-colour textures, and morph targets ("blendshapes") gathered into
// named channels that are driven by one weight each.
//
// This is plain data, loaded once (see gltf_loader.h) and then read-only: safe to share between
// threads as long as nobody mutates it. Units are those of the file (glTF: metres, +Y up, the
// face looks along +Z). Vertex arrays are flat (x, y, z, x, y, z, ...) so they can be uploaded as
// they are.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mimic::avatar {

// Column-major 4x4 matrix (glTF / OpenGL convention).
using Mat4 = std::array<float, 16>;
constexpr Mat4 kIdentity4 = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

struct Texture {
  std::string name;
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4 bytes, row 0 = top of the image (glTF uv v=0)
};

enum class AlphaMode { kOpaque, kMask, kBlend };

struct Material {
  std::string name;
  std::array<float, 4> baseColor = {1, 1, 1, 1};  // linear RGBA factor
  int baseColorTexture = -1;                       // index into AvatarModel::textures, -1 = none
  float metallic = 0, roughness = 0.8f;
  AlphaMode alphaMode = AlphaMode::kOpaque;
  float alphaCutoff = 0.5f;
  bool doubleSided = false;
};

// One morph target of one primitive: per-vertex offsets, added with the channel's weight.
struct MorphTarget {
  int channel = -1;                 // index into AvatarModel::channels
  std::vector<float> positionDelta;  // 3 floats per vertex
  std::vector<float> normalDelta;    // 3 floats per vertex, or empty
};

// An indexed triangle list with one material.
struct Primitive {
  int material = -1;          // index into AvatarModel::materials, -1 = default grey
  std::vector<float> positions;  // 3 per vertex
  std::vector<float> normals;    // 3 per vertex (computed when the file has none)
  std::vector<float> uvs;        // 2 per vertex, or empty
  std::vector<float> colors;     // 4 per vertex (COLOR_0, linear), or empty
  std::vector<uint32_t> indices;  // 3 per triangle
  std::vector<MorphTarget> targets;
  size_t vertexCount() const { return positions.size() / 3; }
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
};

struct Node {
  std::string name;
  int parent = -1;
  std::vector<int> children;
  int mesh = -1;               // index into AvatarModel::meshes, -1 = none
  Mat4 local = kIdentity4;     // transform relative to the parent
  Mat4 world = kIdentity4;     // accumulated transform (root to this node)
};

// A weight the user drives. Several meshes' targets may share a channel (e.g. RPM's head, teeth
// and eyes all have "jawOpen").
struct MorphChannel {
  std::string name;   // name in the file
  std::string arkit;  // canonical ARKit name ("eyeBlinkLeft"), or empty when it is not one
};

// A vertex of the model identified by mesh, primitive and vertex index.
struct VertexRef {
  int mesh = -1, primitive = -1;
  uint32_t vertex = 0;
};

struct Bounds {
  std::array<float, 3> min = {0, 0, 0}, max = {0, 0, 0};
  std::array<float, 3> center() const {
    return {(min[0] + max[0]) / 2, (min[1] + max[1]) / 2, (min[2] + max[2]) / 2};
  }
};

struct AvatarModel {
  std::string sourcePath;
  std::vector<Node> nodes;
  std::vector<int> rootNodes;  // nodes of the default scene
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<MorphChannel> channels;
  // The 68 iBUG landmarks (0-based iBUG order) when the file records them (extras
  // "mimic_ibug68" on a mesh); empty otherwise.
  std::vector<VertexRef> landmarks;
  std::vector<std::string> warnings;  // what was ignored or degraded while loading

  // Channel index for a channel's file name or its ARKit name; nullopt when absent.
  std::optional<int> findChannel(const std::string& name) const;
  // World-space bounds of all mesh vertices at rest (no morphs), and of the meshes that have
  // morph targets (the face) when there are any, else all.
  Bounds bounds() const;
  Bounds morphedMeshBounds() const;
  // World-space position of a vertex at rest.
  std::array<float, 3> worldPosition(const VertexRef& v) const;
  // The first node that instances mesh `mesh` (its world transform places the mesh), or null.
  const Node* nodeOfMesh(int mesh) const;
  size_t vertexCount() const;
};

// Multiplies column-major 4x4 matrices: a * b.
Mat4 multiply(const Mat4& a, const Mat4& b);
std::array<float, 3> transformPoint(const Mat4& m, const std::array<float, 3>& p);

}  // namespace mimic::avatar
