#include "avatar/model/landmark_file.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"

namespace mimic::avatar {
namespace {

constexpr int kLandmarkCount = 68;

std::string meshList(const AvatarModel& model) {
  std::string s;
  for (size_t i = 0; i < model.meshes.size() && i < 12; ++i)
    s += (i ? ", " : "") +
         (model.meshes[i].name.empty() ? "#" + std::to_string(i) : model.meshes[i].name);
  if (model.meshes.size() > 12) s += ", ...";
  return s;
}

core::Result<VertexRef> parseEntry(const nlohmann::json& e, const std::string& where,
                                   const AvatarModel& model) {
  if (!e.is_object()) return core::fail(where + ": expected an object {mesh, primitive, vertex}");
  VertexRef v;
  if (!e.contains("mesh")) return core::fail(where + ": missing \"mesh\"");
  const nlohmann::json& mesh = e.at("mesh");
  if (mesh.is_string()) {
    const std::string name = mesh.get<std::string>();
    for (size_t i = 0; i < model.meshes.size(); ++i)
      if (model.meshes[i].name == name) {
        v.mesh = static_cast<int>(i);
        break;
      }
    if (v.mesh < 0)
      return core::fail(where + ": no mesh named \"" + name + "\" in " + model.sourcePath +
                        " (meshes: " + meshList(model) + ")");
  } else if (mesh.is_number_integer()) {
    const int64_t i = mesh.get<int64_t>();
    if (i < 0 || i >= static_cast<int64_t>(model.meshes.size()))
      return core::fail(where + ": mesh " + std::to_string(i) + " out of range (" +
                        model.sourcePath + " has " + std::to_string(model.meshes.size()) +
                        " meshes)");
    v.mesh = static_cast<int>(i);
  } else {
    return core::fail(where + ": \"mesh\" must be a mesh name or index");
  }
  const Mesh& m = model.meshes[static_cast<size_t>(v.mesh)];
  const std::string meshName = m.name.empty() ? "#" + std::to_string(v.mesh) : m.name;
  v.primitive = 0;
  if (e.contains("primitive")) {
    if (!e.at("primitive").is_number_integer())
      return core::fail(where + ": \"primitive\" must be an integer");
    const int64_t p = e.at("primitive").get<int64_t>();
    if (p < 0 || p >= static_cast<int64_t>(m.primitives.size()))
      return core::fail(where + ": primitive " + std::to_string(p) + " out of range (mesh " +
                        meshName + " has " + std::to_string(m.primitives.size()) + ")");
    v.primitive = static_cast<int>(p);
  } else if (m.primitives.empty()) {
    return core::fail(where + ": mesh " + meshName + " has no primitives");
  }
  if (!e.contains("vertex")) return core::fail(where + ": missing \"vertex\"");
  if (!e.at("vertex").is_number_integer())
    return core::fail(where + ": \"vertex\" must be an integer");
  const int64_t vertex = e.at("vertex").get<int64_t>();
  const size_t count = m.primitives[static_cast<size_t>(v.primitive)].vertexCount();
  if (vertex < 0 || vertex >= static_cast<int64_t>(count))
    return core::fail(where + ": vertex " + std::to_string(vertex) + " out of range (mesh " +
                      meshName + " primitive " + std::to_string(v.primitive) + " has " +
                      std::to_string(count) + " vertices)");
  v.vertex = static_cast<uint32_t>(vertex);
  return v;
}

}  // namespace

core::Result<LandmarkFile> parseLandmarkFile(const std::string& text, const std::string& name,
                                             const AvatarModel& model) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    // The parser's own message says where; parse again with exceptions for it.
    std::string reason = "syntax error";
    try {
      const nlohmann::json again = nlohmann::json::parse(text);
      (void)again;
    } catch (const nlohmann::json::exception& e) {
      // parse_error for bad syntax, out_of_range for a number too large for a double
      // ("1E400": found by fuzz_landmark_file; catching only parse_error let it terminate).
      reason = e.what();
    }
    return core::fail(name + ": not valid JSON (" + reason + ")");
  }
  if (!j.is_object()) return core::fail(name + ": expected a JSON object");
  if (!j.contains("format") || !j.at("format").is_string() ||
      j.at("format").get<std::string>() != kLandmarkFileFormat)
    return core::fail(name + ": \"format\" must be \"" + kLandmarkFileFormat + "\"");
  if (!j.contains("version") || !j.at("version").is_number_integer())
    return core::fail(name + ": missing integer \"version\"");
  if (const int64_t version = j.at("version").get<int64_t>(); version != kLandmarkFileVersion)
    return core::fail(name + ": version " + std::to_string(version) +
                      " is not supported (this mimic reads version " +
                      std::to_string(kLandmarkFileVersion) + ")");
  LandmarkFile out;
  if (j.contains("avatar_hash") && j.at("avatar_hash").is_string())
    out.avatarHash = j.at("avatar_hash").get<std::string>();
  if (j.contains("source") && j.at("source").is_string())
    out.source = j.at("source").get<std::string>();
  if (!j.contains("landmarks") || !j.at("landmarks").is_array())
    return core::fail(name + ": missing array \"landmarks\"");
  const nlohmann::json& list = j.at("landmarks");
  if (list.size() != kLandmarkCount)
    return core::fail(name + ": \"landmarks\" has " + std::to_string(list.size()) +
                      " entries, expected " + std::to_string(kLandmarkCount) + " (iBUG order)");
  for (size_t i = 0; i < list.size(); ++i) {
    auto v = parseEntry(list[i], name + ": landmarks[" + std::to_string(i) + "]", model);
    if (!v) return std::unexpected(v.error());
    out.landmarks.push_back(*v);
  }
  return out;
}

core::Result<LandmarkFile> readLandmarkFile(const std::string& path, const AvatarModel& model) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail(path + ": cannot read landmark file");
  std::stringstream text;
  text << in.rdbuf();
  return parseLandmarkFile(text.str(), path, model);
}

std::string formatLandmarkFile(const LandmarkFile& file, const AvatarModel& model) {
  nlohmann::ordered_json j;
  j["format"] = kLandmarkFileFormat;
  j["version"] = kLandmarkFileVersion;
  if (!file.avatarHash.empty()) j["avatar_hash"] = file.avatarHash;
  if (!file.source.empty()) j["source"] = file.source;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const VertexRef& v : file.landmarks) {
    nlohmann::ordered_json e;
    const std::string& name = model.meshes.at(static_cast<size_t>(v.mesh)).name;
    int same = 0;
    for (const Mesh& m : model.meshes) same += m.name == name;
    if (!name.empty() && same == 1)
      e["mesh"] = name;
    else
      e["mesh"] = v.mesh;
    e["primitive"] = v.primitive;
    e["vertex"] = v.vertex;
    list.push_back(std::move(e));
  }
  j["landmarks"] = std::move(list);
  // One entry per line: readable and diffable.
  std::string s = "{\n";
  bool first = true;
  for (const auto& [key, value] : j.items()) {
    s += first ? "" : ",\n";
    first = false;
    s += "  " + nlohmann::json(key).dump() + ": ";
    if (key != "landmarks") {
      s += value.dump();
      continue;
    }
    s += "[\n";
    for (size_t i = 0; i < value.size(); ++i)
      s += "    " + value[i].dump() + (i + 1 < value.size() ? ",\n" : "\n");
    s += "  ]";
  }
  return s + "\n}\n";
}

core::Result<void> writeLandmarkFile(const std::string& path, const LandmarkFile& file,
                                     const AvatarModel& model) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) return core::fail(parent.string() + ": cannot create folder (" + ec.message() + ")");
  }
  return core::writeFileAtomic(path, formatLandmarkFile(file, model));
}

core::Result<std::string> hashFileContent(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail(path + ": cannot read");
  uint64_t h = 14695981039346656037ull;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buffer[i]);
      h *= 1099511628211ull;
    }
  }
  if (in.bad()) return core::fail(path + ": cannot read");
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return std::string("fnv1a64:") + hex;
}

std::string sidecarPathFor(const std::string& avatarPath) {
  std::filesystem::path p(avatarPath);
  p.replace_extension(".landmarks.json");
  return p.string();
}

}  // namespace mimic::avatar
