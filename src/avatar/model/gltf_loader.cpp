#include "avatar/model/gltf_loader.h"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <set>

#include "avatar/model/arkit_names.h"
#include "avatar/model/gltf_read.h"

namespace mimic::avatar {
namespace {

// Extensions whose presence in extensionsRequired we can honour.
const std::set<std::string> kSupportedRequired = {
    "KHR_mesh_quantization", "EXT_meshopt_compression", "KHR_texture_basisu",
    "KHR_materials_unlit", "KHR_texture_transform"};

struct ImageLoaderState {
  std::vector<std::string> warnings;
};

// Decodes PNG/JPEG through tinygltf's stb loader; KTX2 (KHR_texture_basisu) cannot be decoded
// here, so it becomes an empty image and a warning instead of failing the whole file.
bool loadImage(tinygltf::Image* image, const int index, std::string* err, std::string* warn,
               int reqW, int reqH, const unsigned char* bytes, int size, void* user) {
  static const unsigned char kKtx2[] = {0xAB, 'K', 'T', 'X', ' ', '2', '0'};
  if (size >= 7 && std::memcmp(bytes, kKtx2, 7) == 0) {
    static_cast<ImageLoaderState*>(user)->warnings.push_back(
        "image " + std::to_string(index) +
        " is KTX2/Basis Universal (KHR_texture_basisu), which cannot be decoded: texture dropped");
    image->width = image->height = 0;
    return true;
  }
  return tinygltf::LoadImageData(image, index, err, warn, reqW, reqH, bytes, size, nullptr);
}

int components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

int componentBytes(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// One component as float, normalised per the glTF rules when `normalized`.
float readComponent(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float v; std::memcpy(&v, p, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v = static_cast<int8_t>(*p);
      return normalized ? std::max(v / 127.0f, -1.0f) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0f : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0f, -1.0f) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0f : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4);
      return static_cast<float>(v); }
    default: return 0;
  }
}

class Reader {
 public:
  Reader(const tinygltf::Model& m, const std::string& path) : m_(m), path_(path) {}

  // All elements of accessor `index` as floats (count * components), sparse applied.
  core::Result<std::vector<float>> floats(int index, int wantComponents) const {
    if (index < 0 || index >= static_cast<int>(m_.accessors.size()))
      return core::fail(path_ + ": accessor " + std::to_string(index) + " does not exist");
    const auto& a = m_.accessors[index];
    const int nc = components(a.type), cb = componentBytes(a.componentType);
    if (nc != wantComponents || cb == 0)
      return core::fail(path_ + ": accessor " + std::to_string(index) + " has an unexpected type");
    std::vector<float> out(a.count * nc, 0.0f);
    if (a.bufferView >= 0) {
      auto view = span(a.bufferView, a.byteOffset, a.count, nc * cb);
      if (!view) return std::unexpected(view.error());
      for (size_t i = 0; i < a.count; ++i)
        for (int c = 0; c < nc; ++c)
          out[i * nc + c] = readComponent(view->data + i * view->stride + c * cb,
                                          a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) {
      const auto& s = a.sparse;
      const int ib = componentBytes(s.indices.componentType);
      auto idx = span(s.indices.bufferView, s.indices.byteOffset, s.count, ib);
      auto val = span(s.values.bufferView, s.values.byteOffset, s.count, nc * cb);
      if (!idx || !val) return core::fail(path_ + ": sparse accessor " + std::to_string(index) +
                                          " lies outside its buffer");
      for (int i = 0; i < s.count; ++i) {
        const size_t target = static_cast<size_t>(
            readComponent(idx->data + i * ib, s.indices.componentType, false));
        if (target >= a.count) return core::fail(path_ + ": sparse index out of range");
        for (int c = 0; c < nc; ++c)
          out[target * nc + c] = readComponent(val->data + i * nc * cb + c * cb,
                                               a.componentType, a.normalized);
      }
    }
    return out;
  }

  core::Result<std::vector<uint32_t>> indices(int index) const {
    if (index < 0 || index >= static_cast<int>(m_.accessors.size()))
      return core::fail(path_ + ": index accessor " + std::to_string(index) + " does not exist");
    const auto& a = m_.accessors[index];
    // glTF indices are unsigned integers; a float one cast to uint32 was undefined behaviour
    // (found by fuzz_gltf).
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      return core::fail(path_ + ": index accessor " + std::to_string(index) +
                        " has component type " + std::to_string(a.componentType) +
                        " (expected unsigned byte, short or int)");
    const int cb = componentBytes(a.componentType);
    auto view = span(a.bufferView, a.byteOffset, a.count, cb);
    if (!view) return std::unexpected(view.error());
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i)
      out[i] = static_cast<uint32_t>(readComponent(view->data + i * view->stride,
                                                   a.componentType, false));
    return out;
  }

 private:
  struct Span { const unsigned char* data; size_t stride; };
  core::Result<Span> span(int viewIndex, size_t offset, size_t count, size_t elemBytes) const {
    if (viewIndex < 0 || viewIndex >= static_cast<int>(m_.bufferViews.size()))
      return core::fail(path_ + ": buffer view " + std::to_string(viewIndex) + " does not exist");
    const auto& v = m_.bufferViews[viewIndex];
    if (v.buffer < 0 || v.buffer >= static_cast<int>(m_.buffers.size()))
      return core::fail(path_ + ": buffer view " + std::to_string(viewIndex) + " has no buffer");
    const auto& b = m_.buffers[v.buffer].data;
    const size_t stride = v.byteStride ? v.byteStride : elemBytes;
    const size_t begin = v.byteOffset + offset;
    if (count > 0 && (begin + (count - 1) * stride + elemBytes > b.size() ||
                      offset + (count - 1) * stride + elemBytes > v.byteLength))
      return core::fail(path_ + ": data of buffer view " + std::to_string(viewIndex) +
                        " lies outside its buffer");
    return Span{b.data() + begin, stride};
  }
  const tinygltf::Model& m_;
  const std::string& path_;
};

Mat4 localMatrix(const tinygltf::Node& n) {
  Mat4 m = kIdentity4;
  if (n.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) m[i] = static_cast<float>(n.matrix[i]);
    return m;
  }
  double t[3] = {0, 0, 0}, s[3] = {1, 1, 1}, q[4] = {0, 0, 0, 1};
  for (size_t i = 0; i < n.translation.size() && i < 3; ++i) t[i] = n.translation[i];
  for (size_t i = 0; i < n.scale.size() && i < 3; ++i) s[i] = n.scale[i];
  for (size_t i = 0; i < n.rotation.size() && i < 4; ++i) q[i] = n.rotation[i];
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),
                       2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[c * 4 + row] = static_cast<float>(r[c * 3 + row] * s[c]);
  for (int i = 0; i < 3; ++i) m[12 + i] = static_cast<float>(t[i]);
  return m;
}

void computeNormals(Primitive& p) {
  p.normals.assign(p.positions.size(), 0.0f);
  for (size_t t = 0; t + 2 < p.indices.size(); t += 3) {
    const float* a = &p.positions[3 * p.indices[t]];
    const float* b = &p.positions[3 * p.indices[t + 1]];
    const float* c = &p.positions[3 * p.indices[t + 2]];
    const float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const float v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                        u[0] * v[1] - u[1] * v[0]};
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) p.normals[3 * p.indices[t + k] + i] += n[i];
  }
  for (size_t v = 0; v < p.vertexCount(); ++v) {
    float* n = &p.normals[3 * v];
    const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0) for (int i = 0; i < 3; ++i) n[i] /= len;
  }
}

int channelFor(AvatarModel& out, const std::string& name) {
  for (size_t i = 0; i < out.channels.size(); ++i)
    if (out.channels[i].name == name) return static_cast<int>(i);
  out.channels.push_back({name, canonicalArkitName(name).value_or("")});
  return static_cast<int>(out.channels.size()) - 1;
}

core::Result<void> convertMesh(const tinygltf::Model& m, int meshIndex, const Reader& r,
                               const std::string& path, AvatarModel& out) {
  const tinygltf::Mesh& src = m.meshes[meshIndex];
  Mesh mesh;
  mesh.name = src.name.empty() ? "mesh" + std::to_string(meshIndex) : src.name;
  std::vector<std::string> targetNames;
  if (src.extras.Has("targetNames") && src.extras.Get("targetNames").IsArray())
    for (size_t i = 0; i < src.extras.Get("targetNames").ArrayLen(); ++i)
      targetNames.push_back(src.extras.Get("targetNames").Get(static_cast<int>(i)).Get<std::string>());
  for (const auto& sp : src.primitives) {
    if (sp.mode != TINYGLTF_MODE_TRIANGLES && sp.mode != -1) {
      out.warnings.push_back(mesh.name + ": primitive mode " + std::to_string(sp.mode) +
                             " (not triangles) skipped");
      continue;
    }
    auto pos = sp.attributes.find("POSITION");
    if (pos == sp.attributes.end()) return core::fail(path + ": " + mesh.name + ": a primitive has no POSITION");
    Primitive p;
    p.material = sp.material;
    auto positions = r.floats(pos->second, 3);
    if (!positions) return std::unexpected(positions.error());
    p.positions = std::move(*positions);
    if (auto it = sp.attributes.find("NORMAL"); it != sp.attributes.end()) {
      auto n = r.floats(it->second, 3);
      if (!n) return std::unexpected(n.error());
      p.normals = std::move(*n);
    }
    if (auto it = sp.attributes.find("TEXCOORD_0"); it != sp.attributes.end()) {
      auto uv = r.floats(it->second, 2);
      if (!uv) return std::unexpected(uv.error());
      p.uvs = std::move(*uv);
    }
    if (auto it = sp.attributes.find("COLOR_0"); it != sp.attributes.end()) {
      const int nc = components(m.accessors[it->second].type);
      auto c = r.floats(it->second, nc == 3 ? 3 : 4);
      if (!c) return std::unexpected(c.error());
      if (nc == 3) {
        p.colors.reserve(c->size() / 3 * 4);
        for (size_t i = 0; i < c->size(); i += 3)
          p.colors.insert(p.colors.end(), {(*c)[i], (*c)[i + 1], (*c)[i + 2], 1.0f});
      } else {
        p.colors = std::move(*c);
      }
    }
    if (sp.indices >= 0) {
      auto idx = r.indices(sp.indices);
      if (!idx) return std::unexpected(idx.error());
      p.indices = std::move(*idx);
    } else {
      p.indices.resize(p.vertexCount());
      for (size_t i = 0; i < p.indices.size(); ++i) p.indices[i] = static_cast<uint32_t>(i);
    }
    for (uint32_t i : p.indices)
      if (i >= p.vertexCount()) return core::fail(path + ": " + mesh.name + ": vertex index out of range");
    if (p.normals.size() != p.positions.size()) computeNormals(p);
    if (p.uvs.size() / 2 != p.vertexCount()) p.uvs.clear();
    if (p.colors.size() / 4 != p.vertexCount()) p.colors.clear();
    for (size_t t = 0; t < sp.targets.size(); ++t) {
      MorphTarget target;
      const std::string name = t < targetNames.size() ? targetNames[t]
                                                      : mesh.name + "_target" + std::to_string(t);
      target.channel = channelFor(out, name);
      if (auto it = sp.targets[t].find("POSITION"); it != sp.targets[t].end()) {
        auto d = r.floats(it->second, 3);
        if (!d) return std::unexpected(d.error());
        target.positionDelta = std::move(*d);
      }
      if (auto it = sp.targets[t].find("NORMAL"); it != sp.targets[t].end()) {
        auto d = r.floats(it->second, 3);
        if (!d) return std::unexpected(d.error());
        target.normalDelta = std::move(*d);
      }
      if (target.positionDelta.size() != p.positions.size()) target.positionDelta.assign(p.positions.size(), 0.0f);
      if (target.normalDelta.size() != p.positions.size()) target.normalDelta.clear();
      p.targets.push_back(std::move(target));
    }
    mesh.primitives.push_back(std::move(p));
  }
  if (meshIndex == static_cast<int>(out.meshes.size())) out.meshes.push_back(std::move(mesh));
  if (src.extras.Has("mimic_ibug68")) {
    const auto& list = src.extras.Get("mimic_ibug68");
    const int prim = src.extras.Has("mimic_ibug68_primitive")
                         ? src.extras.Get("mimic_ibug68_primitive").GetNumberAsInt() : 0;
    if (!list.IsArray() || list.ArrayLen() != 68)
      return core::fail(path + ": extras.mimic_ibug68 of mesh " + std::to_string(meshIndex) +
                        " must list 68 vertex indices");
    for (int i = 0; i < 68; ++i)
      out.landmarks.push_back({meshIndex, prim, static_cast<uint32_t>(list.Get(i).GetNumberAsInt())});
  }
  return {};
}

}  // namespace

core::Result<AvatarModel> loadGltf(const std::string& path) {
  tinygltf::TinyGLTF gltf;
  ImageLoaderState images;
  gltf.SetImageLoader(&loadImage, &images);
  tinygltf::Model m;
  if (auto read = readGltfFile(path, gltf, m); !read) return std::unexpected(read.error());
  for (const auto& ext : m.extensionsRequired)
    if (!kSupportedRequired.count(ext))
      return core::fail(path + ": requires glTF extension " + ext + ", which is not supported");

  AvatarModel out;
  out.sourcePath = path;
  out.warnings = images.warnings;
  if (!m.skins.empty())
    out.warnings.push_back(std::to_string(m.skins.size()) +
                           " skin(s) ignored: skinned meshes are drawn in their bind pose");
  if (!m.animations.empty())
    out.warnings.push_back(std::to_string(m.animations.size()) + " animation(s) ignored");
  for (const auto& ext : m.extensionsUsed)
    if (ext == "KHR_texture_transform")
      out.warnings.push_back("KHR_texture_transform ignored (texture coordinates untransformed)");

  for (const auto& img : m.images) {
    Texture t;
    t.name = img.name;
    if (img.width > 0 && img.height > 0 && img.bits == 8 && img.component >= 1) {
      t.width = img.width;
      t.height = img.height;
      t.rgba.resize(size_t(t.width) * t.height * 4);
      for (size_t i = 0; i < size_t(t.width) * t.height; ++i)
        for (int c = 0; c < 4; ++c) {
          const int src = img.component >= 3 ? c : (c < 3 ? 0 : 1);
          t.rgba[i * 4 + c] = src < img.component ? img.image[i * img.component + src]
                                                  : (c == 3 ? 255 : img.image[i * img.component]);
        }
    }
    out.textures.push_back(std::move(t));
  }
  for (const auto& mat : m.materials) {
    Material om;
    om.name = mat.name;
    const auto& pbr = mat.pbrMetallicRoughness;
    for (int i = 0; i < 4 && i < static_cast<int>(pbr.baseColorFactor.size()); ++i)
      om.baseColor[i] = static_cast<float>(pbr.baseColorFactor[i]);
    om.metallic = static_cast<float>(pbr.metallicFactor);
    om.roughness = static_cast<float>(pbr.roughnessFactor);
    om.alphaMode = mat.alphaMode == "BLEND" ? AlphaMode::kBlend
                   : mat.alphaMode == "MASK" ? AlphaMode::kMask : AlphaMode::kOpaque;
    om.alphaCutoff = static_cast<float>(mat.alphaCutoff);
    om.doubleSided = mat.doubleSided;
    const int tex = pbr.baseColorTexture.index;
    if (tex >= 0 && tex < static_cast<int>(m.textures.size())) {
      const int src = m.textures[tex].source;
      if (src >= 0 && src < static_cast<int>(out.textures.size()) && !out.textures[src].rgba.empty())
        om.baseColorTexture = src;
      else
        out.warnings.push_back("material '" + mat.name + "': base colour texture not decodable, colour factor used");
    }
    out.materials.push_back(om);
  }

  Reader reader(m, path);
  for (int i = 0; i < static_cast<int>(m.meshes.size()); ++i)
    if (auto r = convertMesh(m, i, reader, path, out); !r) return std::unexpected(r.error());
  for (auto& p : out.meshes)
    for (auto& prim : p.primitives)
      if (prim.material >= static_cast<int>(out.materials.size())) prim.material = -1;

  out.nodes.resize(m.nodes.size());
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    Node& n = out.nodes[i];
    n.name = m.nodes[i].name;
    n.mesh = m.nodes[i].mesh < static_cast<int>(out.meshes.size()) ? m.nodes[i].mesh : -1;
    n.local = localMatrix(m.nodes[i]);
    n.children = m.nodes[i].children;
    for (int c : n.children) {
      if (c < 0 || c >= static_cast<int>(m.nodes.size()) || c == static_cast<int>(i))
        return core::fail(path + ": node " + std::to_string(i) + " has an invalid child");
      out.nodes[c].parent = static_cast<int>(i);
    }
  }
  const int scene = m.defaultScene >= 0 ? m.defaultScene : 0;
  if (scene < static_cast<int>(m.scenes.size())) {
    out.rootNodes = m.scenes[scene].nodes;
  } else {
    for (size_t i = 0; i < out.nodes.size(); ++i)
      if (out.nodes[i].parent < 0) out.rootNodes.push_back(static_cast<int>(i));
  }
  // Accumulate world matrices top-down; nodes outside the default scene keep mesh = -1 so
  // they are not drawn.
  std::vector<bool> reached(out.nodes.size(), false);
  std::vector<std::pair<int, Mat4>> stack;
  for (int r : out.rootNodes)
    if (r >= 0 && r < static_cast<int>(out.nodes.size())) stack.push_back({r, kIdentity4});
  while (!stack.empty()) {
    auto [i, parent] = stack.back();
    stack.pop_back();
    if (reached[i]) return core::fail(path + ": the node hierarchy has a cycle");
    reached[i] = true;
    out.nodes[i].world = multiply(parent, out.nodes[i].local);
    for (int c : out.nodes[i].children) stack.push_back({c, out.nodes[i].world});
  }
  for (size_t i = 0; i < out.nodes.size(); ++i)
    if (!reached[i]) out.nodes[i].mesh = -1;
  if (out.vertexCount() == 0) return core::fail(path + ": the file has no triangle meshes");
  return out;
}

}  // namespace mimic::avatar
