#include "avatar/model/default_head_gltf.h"

#include <algorithm>

#include "avatar/model/arkit_names.h"

namespace mimic::avatar {
namespace {

struct Writer {
  tinygltf::Model model;
  std::vector<unsigned char>& bin() { return model.buffers[0].data; }

  int add(const void* data, size_t bytes, int target) {
    auto& b = bin();
    while (b.size() % 4) b.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = b.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    b.insert(b.end(), p, p + bytes);
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size()) - 1;
  }

  int floats(const std::vector<float>& v, int components, bool minMax) {
    tinygltf::Accessor a;
    a.bufferView = add(v.data(), v.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = v.size() / components;
    a.type = components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
    if (minMax) {
      a.minValues.assign(components, 1e30);
      a.maxValues.assign(components, -1e30);
      for (size_t i = 0; i < v.size(); ++i) {
        a.minValues[i % components] = std::min<double>(a.minValues[i % components], v[i]);
        a.maxValues[i % components] = std::max<double>(a.maxValues[i % components], v[i]);
      }
    }
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  }

  int indices(const std::vector<uint32_t>& v) {
    tinygltf::Accessor a;
    a.bufferView = add(v.data(), v.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.count = v.size();
    a.type = TINYGLTF_TYPE_SCALAR;
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  }
};

}  // namespace

tinygltf::Model defaultHeadGltf(const DefaultHead& head, const std::string& generator) {
  Writer w;
  w.model.asset.version = "2.0";
  w.model.asset.generator = generator;
  w.model.buffers.resize(1);
  tinygltf::Mesh mesh;
  mesh.name = "DefaultHead";
  for (size_t k = 0; k < head.primitives.size(); ++k) {
    const auto& g = head.primitives[k];
    tinygltf::Material mat;
    mat.name = g.name;
    mat.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
    mat.pbrMetallicRoughness.metallicFactor = 0;
    mat.pbrMetallicRoughness.roughnessFactor = g.roughness;
    w.model.materials.push_back(mat);
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.material = static_cast<int>(k);
    p.attributes["POSITION"] = w.floats(g.positions, 3, true);
    p.attributes["NORMAL"] = w.floats(g.normals, 3, false);
    p.attributes["COLOR_0"] = w.floats(g.colors, 4, false);
    p.indices = w.indices(g.indices);
    for (size_t t = 0; t < g.targetPositions.size(); ++t)
      p.targets.push_back({{"POSITION", w.floats(g.targetPositions[t], 3, true)},
                           {"NORMAL", w.floats(g.targetNormals[t], 3, false)}});
    mesh.primitives.push_back(p);
  }
  tinygltf::Value::Array names, landmarks;
  for (auto n : kArkitNames) names.emplace_back(std::string(n));
  for (uint32_t v : head.landmarks) landmarks.emplace_back(static_cast<int>(v));
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(names);
  extras["mimic_ibug68"] = tinygltf::Value(landmarks);
  extras["mimic_ibug68_primitive"] = tinygltf::Value(0);
  mesh.extras = tinygltf::Value(extras);
  mesh.weights.assign(kArkitNames.size(), 0.0);
  w.model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.name = "Head";
  node.mesh = 0;
  w.model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.name = "DefaultHead";
  scene.nodes = {0};
  w.model.scenes.push_back(scene);
  w.model.defaultScene = 0;
  return std::move(w.model);
}

}  // namespace mimic::avatar
