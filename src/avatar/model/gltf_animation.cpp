#include "avatar/model/gltf_animation.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "avatar/model/arkit_names.h"
#include "avatar/model/gltf_read.h"
#include "core/atomic_file.h"

namespace mimic::avatar {
namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Appends bytes to buffer 0 as a new buffer view (no target: animation data).
int addView(tinygltf::Model& m, const void* data, size_t bytes) {
  if (m.buffers.empty()) m.buffers.emplace_back();
  auto& b = m.buffers[0].data;
  while (b.size() % 4) b.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = b.size();
  view.byteLength = bytes;
  const auto* p = static_cast<const unsigned char*>(data);
  b.insert(b.end(), p, p + bytes);
  m.bufferViews.push_back(view);
  return static_cast<int>(m.bufferViews.size()) - 1;
}

int addFloatAccessor(tinygltf::Model& m, const std::vector<float>& v, int type, int components,
                     bool minMax) {
  tinygltf::Accessor a;
  a.bufferView = addView(m, v.data(), v.size() * sizeof(float));
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  a.count = v.size() / components;
  if (minMax && !v.empty()) {
    a.minValues.assign(components, v[0]);
    a.maxValues.assign(components, v[0]);
    for (size_t i = 0; i < v.size(); ++i) {
      a.minValues[i % components] = std::min<double>(a.minValues[i % components], v[i]);
      a.maxValues[i % components] = std::max<double>(a.maxValues[i % components], v[i]);
    }
  }
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}

// The target names the loader gives mesh `index` (gltf_loader.cpp meshFrom).
std::vector<std::string> targetNames(const tinygltf::Mesh& mesh, int index, size_t count) {
  const std::string meshName = mesh.name.empty() ? "mesh" + std::to_string(index) : mesh.name;
  std::vector<std::string> names;
  if (mesh.extras.Has("targetNames") && mesh.extras.Get("targetNames").IsArray()) {
    const auto& list = mesh.extras.Get("targetNames");
    for (size_t i = 0; i < list.ArrayLen(); ++i) {
      const auto& v = list.Get(static_cast<int>(i));
      names.push_back(v.IsString() ? v.Get<std::string>() : std::string());
    }
  }
  names.resize(std::max(names.size(), count));
  for (size_t t = 0; t < count; ++t)
    if (t >= names.size() || names[t].empty() || names.size() > count + 1000)
      names[t] = meshName + "_target" + std::to_string(t);
  names.resize(count);
  return names;
}

int nodeByIndexValue(const tinygltf::Value& v, size_t nodes) {
  if (!v.IsNumber() && !v.IsInt()) return -1;
  const int i = v.GetNumberAsInt();
  return i >= 0 && static_cast<size_t>(i) < nodes ? i : -1;
}

int vrmHeadBone(const tinygltf::Model& m) {
  if (auto it = m.extensions.find("VRM"); it != m.extensions.end()) {  // VRM 0.x
    const auto& bones = it->second.Get("humanoid").Get("humanBones");
    if (bones.IsArray())
      for (size_t i = 0; i < bones.ArrayLen(); ++i) {
        const auto& b = bones.Get(static_cast<int>(i));
        if (b.Get("bone").IsString() && b.Get("bone").Get<std::string>() == "head")
          return nodeByIndexValue(b.Get("node"), m.nodes.size());
      }
  }
  if (auto it = m.extensions.find("VRMC_vrm"); it != m.extensions.end())  // VRM 1.0
    return nodeByIndexValue(it->second.Get("humanoid").Get("humanBones").Get("head").Get("node"),
                            m.nodes.size());
  return -1;
}

int findHeadNode(const tinygltf::Model& m) {
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].name == "Head") return static_cast<int>(i);
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (lower(m.nodes[i].name) == "head") return static_cast<int>(i);
  if (const int vrm = vrmHeadBone(m); vrm >= 0) return vrm;
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const std::string n = lower(m.nodes[i].name);
    if (n.size() > 4 && n.ends_with("head") && std::strchr(":_. |", n[n.size() - 5]))
      return static_cast<int>(i);
  }
  return -1;
}

Eigen::Quaterniond restRotation(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    Eigen::Matrix3d r;
    for (int c = 0; c < 3; ++c)
      for (int row = 0; row < 3; ++row) r(row, c) = n.matrix[c * 4 + row];
    for (int c = 0; c < 3; ++c) {
      const double s = r.col(c).norm();
      if (s > 0) r.col(c) /= s;
    }
    if (r.determinant() < 0) r.col(0) = -r.col(0);  // a mirrored node: keep a rotation
    return Eigen::Quaterniond(r).normalized();
  }
  if (n.rotation.size() == 4)
    return Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2])
        .normalized();
  return Eigen::Quaterniond::Identity();
}

// glTF forbids animating a node given as a matrix: rewrite it as TRS (no shear assumed).
void matrixToTrs(tinygltf::Node& n) {
  if (n.matrix.size() != 16) return;
  const Eigen::Quaterniond q = restRotation(n);
  std::vector<double> s(3);
  for (int c = 0; c < 3; ++c)
    s[c] = std::sqrt(n.matrix[c * 4] * n.matrix[c * 4] + n.matrix[c * 4 + 1] * n.matrix[c * 4 + 1] +
                     n.matrix[c * 4 + 2] * n.matrix[c * 4 + 2]);
  Eigen::Matrix3d r;
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) r(row, c) = n.matrix[c * 4 + row];
  if (r.determinant() < 0) s[0] = -s[0];
  n.translation = {n.matrix[12], n.matrix[13], n.matrix[14]};
  n.rotation = {q.x(), q.y(), q.z(), q.w()};
  n.scale = s;
  n.matrix.clear();
}

// The rest world rotation of node `index`'s parents (identity for a root).
Eigen::Quaterniond parentWorldRotation(const tinygltf::Model& m, int index) {
  std::vector<int> parent(m.nodes.size(), -1);
  for (size_t i = 0; i < m.nodes.size(); ++i)
    for (int c : m.nodes[i].children)
      if (c >= 0 && static_cast<size_t>(c) < m.nodes.size()) parent[c] = static_cast<int>(i);
  Eigen::Quaterniond p = Eigen::Quaterniond::Identity();
  for (int i = parent[index], guard = 0; i >= 0 && guard < static_cast<int>(m.nodes.size());
       i = parent[i], ++guard)
    p = restRotation(m.nodes[i]) * p;
  return p;
}

int addHeadRoot(tinygltf::Model& m) {
  if (m.scenes.empty()) {  // a scene-less file: every parentless node becomes a root
    std::vector<bool> child(m.nodes.size(), false);
    for (const auto& n : m.nodes)
      for (int c : n.children)
        if (c >= 0 && static_cast<size_t>(c) < child.size()) child[c] = true;
    tinygltf::Scene s;
    for (size_t i = 0; i < m.nodes.size(); ++i)
      if (!child[i]) s.nodes.push_back(static_cast<int>(i));
    m.scenes.push_back(s);
    m.defaultScene = 0;
  }
  auto& scene =
      m.scenes[m.defaultScene >= 0 && static_cast<size_t>(m.defaultScene) < m.scenes.size()
                   ? m.defaultScene
                   : 0];
  tinygltf::Node root;
  root.name = "mimic_head";
  root.children = scene.nodes;
  m.nodes.push_back(root);
  const int index = static_cast<int>(m.nodes.size()) - 1;
  scene.nodes = {index};
  return index;
}

bool noImageLoad(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                 const unsigned char*, int, void*) {
  return true;  // keep the image as it is in the file (bufferView or uri), undecoded
}

bool noImageWrite(const std::string*, const std::string*, const tinygltf::Image*, bool,
                  std::string*, void*) {
  return false;  // keep the image's uri (or bufferView) as loaded
}

std::string mimeFor(const std::string& uri) {
  const std::string l = lower(uri);
  if (l.ends_with(".png")) return "image/png";
  if (l.ends_with(".jpg") || l.ends_with(".jpeg")) return "image/jpeg";
  if (l.ends_with(".ktx2")) return "image/ktx2";
  if (l.ends_with(".webp")) return "image/webp";
  return "application/octet-stream";
}

}  // namespace

core::Result<AnimationSummary> addAnimation(tinygltf::Model& model, const AnimationTrack& track,
                                            const std::string& name) {
  const size_t frames = track.timesUs.size();
  const size_t channels = track.channels.size();
  if (frames == 0) return core::fail("the animation has no frames");
  if (track.weights.size() != frames * channels || track.head.size() != frames)
    return core::fail("the animation's weights or head series do not have one entry per frame");
  std::vector<float> times(frames);
  for (size_t i = 0; i < frames; ++i) {
    times[i] = static_cast<float>(static_cast<double>(track.timesUs[i] - track.timesUs[0]) * 1e-6);
    if (i > 0 && !(times[i] > times[i - 1]))
      return core::fail("the animation's times are not strictly increasing (key " +
                        std::to_string(i) + ")");
  }
  AnimationSummary summary;
  summary.durationS = times.back();
  std::map<std::string, size_t> byName, byArkit;
  for (size_t c = 0; c < channels; ++c) {
    byName.emplace(track.channels[c], c);
    if (auto k = canonicalArkitName(track.channels[c])) byArkit.emplace(*k, c);
  }

  tinygltf::Animation anim;
  anim.name = name;
  const int input = addFloatAccessor(model, times, TINYGLTF_TYPE_SCALAR, 1, true);
  auto addSampler = [&](int output) {
    tinygltf::AnimationSampler s;
    s.input = input;
    s.output = output;
    s.interpolation = "LINEAR";
    anim.samplers.push_back(s);
    return static_cast<int>(anim.samplers.size()) - 1;
  };

  std::map<int, int> meshOutput;  // mesh -> its weights accessor (a mesh instanced twice shares it)
  for (size_t n = 0; n < model.nodes.size(); ++n) {
    const int mi = model.nodes[n].mesh;
    if (mi < 0 || static_cast<size_t>(mi) >= model.meshes.size()) continue;
    const auto& mesh = model.meshes[mi];
    if (mesh.primitives.empty() || mesh.primitives[0].targets.empty()) continue;
    auto it = meshOutput.find(mi);
    if (it == meshOutput.end()) {
      const size_t count = mesh.primitives[0].targets.size();
      const auto names = targetNames(mesh, mi, count);
      std::vector<int> source(count, -1);
      std::vector<float> defaults(count, 0.0f);
      for (size_t t = 0; t < count; ++t) {
        if (t < mesh.weights.size()) defaults[t] = static_cast<float>(mesh.weights[t]);
        if (auto f = byName.find(names[t]); f != byName.end()) {
          source[t] = static_cast<int>(f->second);
          ++summary.targetsByName;
        } else if (auto k = canonicalArkitName(names[t]); k && byArkit.count(*k)) {
          source[t] = static_cast<int>(byArkit.at(*k));
          ++summary.targetsByArkit;
        } else {
          ++summary.targetsDefault;
        }
      }
      summary.targets += static_cast<int>(count);
      std::vector<float> out(frames * count);
      for (size_t f = 0; f < frames; ++f)
        for (size_t t = 0; t < count; ++t)
          out[f * count + t] =
              source[t] >= 0 ? track.weights[f * channels + source[t]] : defaults[t];
      it = meshOutput.emplace(mi, addFloatAccessor(model, out, TINYGLTF_TYPE_SCALAR, 1, false))
               .first;
    }
    tinygltf::AnimationChannel ch;
    ch.sampler = addSampler(it->second);
    ch.target_node = static_cast<int>(n);
    ch.target_path = "weights";
    anim.channels.push_back(ch);
    ++summary.weightNodes;
  }

  int head = findHeadNode(model);
  if (head < 0) {
    head = addHeadRoot(model);
    summary.headAdded = true;
  }
  summary.headNode = model.nodes[head].name;
  const Eigen::Quaterniond parent = parentWorldRotation(model, head);
  matrixToTrs(model.nodes[head]);
  const Eigen::Quaterniond rest = restRotation(model.nodes[head]);
  std::vector<float> rotations(frames * 4);
  for (size_t f = 0; f < frames; ++f) {
    const auto r = headQuaternion(track.head[f]);
    const Eigen::Quaterniond world(r[3], r[0], r[1], r[2]);
    Eigen::Quaterniond q = (parent.conjugate() * world * parent * rest).normalized();
    // Keep consecutive keys in the same hemisphere so LINEAR (slerp) takes the short way.
    if (f > 0) {
      const float* prev = &rotations[(f - 1) * 4];
      if (prev[0] * q.x() + prev[1] * q.y() + prev[2] * q.z() + prev[3] * q.w() < 0)
        q.coeffs() = -q.coeffs();
    }
    rotations[f * 4 + 0] = static_cast<float>(q.x());
    rotations[f * 4 + 1] = static_cast<float>(q.y());
    rotations[f * 4 + 2] = static_cast<float>(q.z());
    rotations[f * 4 + 3] = static_cast<float>(q.w());
  }
  tinygltf::AnimationChannel rot;
  rot.sampler = addSampler(addFloatAccessor(model, rotations, TINYGLTF_TYPE_VEC4, 4, false));
  rot.target_node = head;
  rot.target_path = "rotation";
  anim.channels.push_back(rot);
  model.animations.push_back(std::move(anim));
  return summary;
}

core::Result<tinygltf::Model> loadGltfDocument(const std::string& path) {
  tinygltf::TinyGLTF gltf;
  gltf.SetImageLoader(&noImageLoad, nullptr);
  tinygltf::Model m;
  std::string warn;
  if (auto read = readGltfFile(path, gltf, m, &warn); !read) return std::unexpected(read.error());
  const auto slash = path.find_last_of('/');
  const std::string base = slash == std::string::npos ? "." : path.substr(0, slash);
  if (!warn.empty()) spdlog::debug("{}: tinygltf: {}", path, warn);
  // A .gltf's external buffer 0 becomes the GLB's binary chunk (tinygltf loaded its bytes).
  if (!m.buffers.empty() && !m.buffers[0].uri.empty()) m.buffers[0].uri.clear();
  // External images move into buffer 0 so the .glb does not depend on files beside the .gltf.
  for (auto& img : m.images) {
    if (img.uri.empty() || img.bufferView >= 0 || img.uri.starts_with("data:")) continue;
    std::ifstream in(base + "/" + img.uri, std::ios::binary);
    if (!in) return core::fail(path + ": image " + img.uri + ": cannot open the file");
    std::vector<unsigned char> data((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
    img.bufferView = addView(m, data.data(), data.size());
    if (img.mimeType.empty()) img.mimeType = mimeFor(img.uri);
    img.uri.clear();
  }
  return m;
}

core::Result<void> writeGlb(const tinygltf::Model& model, const std::string& path) {
  tinygltf::TinyGLTF gltf;
  gltf.SetImageWriter(&noImageWrite, nullptr);
  std::ostringstream out;
  if (!gltf.WriteGltfSceneToStream(&model, out, false, true))
    return core::fail(path + ": cannot serialise the glTF document");
  return core::writeFileAtomic(path, out.str());
}

}  // namespace mimic::avatar
