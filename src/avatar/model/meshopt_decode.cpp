#include "avatar/model/meshopt_decode.h"

#include <cstring>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

namespace mimic::avatar {
namespace {

using nlohmann::json;
constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

uint32_t readU32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
void writeU32(std::vector<uint8_t>& b, uint32_t v) {
  uint8_t bytes[4];
  std::memcpy(bytes, &v, 4);
  b.insert(b.end(), bytes, bytes + 4);
}

struct Glb {
  std::string jsonText;
  std::vector<uint8_t> bin;
};

core::Result<Glb> splitGlb(const std::vector<uint8_t>& glb, const std::string& path) {
  if (glb.size() < 20 || readU32(glb, 0) != kGlbMagic)
    return core::fail(path + ": not a binary glTF (GLB) file");
  Glb out;
  size_t at = 12;
  const size_t total = std::min<size_t>(readU32(glb, 8), glb.size());
  while (at + 8 <= total) {
    const uint32_t length = readU32(glb, at), type = readU32(glb, at + 4);
    if (at + 8 + length > total) return core::fail(path + ": truncated GLB chunk");
    const auto* data = glb.data() + at + 8;
    if (type == kChunkJson) out.jsonText.assign(reinterpret_cast<const char*>(data), length);
    if (type == kChunkBin && out.bin.empty()) out.bin.assign(data, data + length);
    at += 8 + ((length + 3) & ~3u);
  }
  if (out.jsonText.empty()) return core::fail(path + ": GLB has no JSON chunk");
  return out;
}

void listRemove(json& j, const char* key, const std::string& value) {
  if (!j.contains(key)) return;
  json kept = json::array();
  for (const auto& v : j[key])
    if (!(v.is_string() && v.get<std::string>() == value)) kept.push_back(v);
  if (kept.empty())
    j.erase(key);
  else
    j[key] = kept;
}

}  // namespace

bool glbUsesMeshopt(const std::vector<uint8_t>& glb) {
  auto split = splitGlb(glb, "");
  if (!split) return false;
  return split->jsonText.find("EXT_meshopt_compression") != std::string::npos;
}

namespace {

// The largest stream decoded (count x byteStride): a few-KB file cannot ask for gigabytes.
constexpr size_t kMaxDecodedBytes = size_t{64} << 20;

// What is wrong with a stream's parameters for libmeshoptimizer (which asserts on them), or "".
// The limits are the extension's: ATTRIBUTES strides are multiples of 4 up to 256, index
// strides 2 or 4, triangle lists hold whole triangles, each filter has its strides.
std::string badStream(const std::string& mode, const std::string& filter, size_t stride,
                      size_t count) {
  if (filter != "NONE" && filter != "OCTAHEDRAL" && filter != "QUATERNION" && filter != "EXPONENTIAL")
    return "filter " + filter + " is not supported";
  const std::string s = std::to_string(stride);
  if (mode == "ATTRIBUTES") {
    if (stride == 0 || stride > 256 || stride % 4 != 0)
      return "ATTRIBUTES byteStride " + s + " is not a multiple of 4 in 4..256";
    if (filter == "OCTAHEDRAL" && stride != 4 && stride != 8)
      return "OCTAHEDRAL byteStride " + s + " is not 4 or 8";
    if (filter == "QUATERNION" && stride != 8) return "QUATERNION byteStride " + s + " is not 8";
  } else if (mode == "TRIANGLES" || mode == "INDICES") {
    if (stride != 2 && stride != 4) return mode + " byteStride " + s + " is not 2 or 4";
    if (mode == "TRIANGLES" && count % 3 != 0)
      return "TRIANGLES count " + std::to_string(count) + " is not a multiple of 3";
    if (filter != "NONE") return mode + " stream with filter " + filter;
  } else {
    return "mode " + mode + " is not supported";
  }
  if (count > kMaxDecodedBytes / stride)
    return "stream of " + std::to_string(count) + " x " + s + " bytes is larger than " +
           std::to_string(kMaxDecodedBytes >> 20) + " MiB";
  return {};
}

core::Result<std::vector<uint8_t>> decode(const std::vector<uint8_t>& glb, const std::string& path) {
  auto split = splitGlb(glb, path);
  if (!split) return std::unexpected(split.error());
  json doc = json::parse(split->jsonText, nullptr, false);
  if (doc.is_discarded()) return core::fail(path + ": GLB JSON chunk is not valid JSON");
  const std::string kExt = "EXT_meshopt_compression";
  std::vector<uint8_t>& bin = split->bin;
  json& buffers = doc["buffers"];
  if (!buffers.is_array() || buffers.empty()) return core::fail(path + ": no buffers");
  // The GLB binary chunk is buffer 0 when that buffer has no uri; the compressed streams must
  // live there (external .bin files are not supported for meshopt sources).
  if (buffers[0].contains("uri"))
    return core::fail(path + ": " + kExt + " with an external buffer is not supported");
  if (!doc.contains("bufferViews") || !doc["bufferViews"].is_array()) return core::fail(path + ": no bufferViews");

  // Streams must lie in the chunk as read, not in the decoded data appended to it below.
  const size_t chunkSize = bin.size();
  for (auto& view : doc["bufferViews"]) {
    if (!view.contains("extensions") || !view["extensions"].contains(kExt)) continue;
    const json& e = view["extensions"][kExt];
    const int source = e.value("buffer", 0);
    if (source != 0)
      return core::fail(path + ": " + kExt + " source buffer " + std::to_string(source) +
                        " is not the GLB binary chunk (not supported)");
    const size_t offset = e.value("byteOffset", size_t{0}), length = e.value("byteLength", size_t{0});
    const size_t stride = e.value("byteStride", size_t{0}), count = e.value("count", size_t{0});
    const std::string mode = e.value("mode", std::string("ATTRIBUTES"));
    const std::string filter = e.value("filter", std::string("NONE"));
    if (offset > chunkSize || length > chunkSize - offset)
      return core::fail(path + ": " + kExt + " stream lies outside the binary chunk");
    if (const std::string bad = badStream(mode, filter, stride, count); !bad.empty())
      return core::fail(path + ": " + kExt + " " + bad);
    std::vector<uint8_t> out(count * stride);
    const uint8_t* src = bin.data() + offset;
    int rc = 0;
    if (mode == "ATTRIBUTES") {
      rc = meshopt_decodeVertexBuffer(out.data(), count, stride, src, length);
      if (rc == 0 && filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), count, stride);
      if (rc == 0 && filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), count, stride);
      if (rc == 0 && filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), count, stride);
    } else if (mode == "TRIANGLES") {
      rc = meshopt_decodeIndexBuffer(out.data(), count, stride, src, length);
    } else {
      rc = meshopt_decodeIndexSequence(out.data(), count, stride, src, length);
    }
    if (rc != 0)
      return core::fail(path + ": " + kExt + " stream is corrupt (meshoptimizer error " +
                        std::to_string(rc) + ")");
    while (bin.size() % 16) bin.push_back(0);
    view["buffer"] = 0;
    view["byteOffset"] = bin.size();
    view["byteLength"] = out.size();
    bin.insert(bin.end(), out.begin(), out.end());
    view["extensions"].erase(kExt);
    if (view["extensions"].empty()) view.erase("extensions");
  }

  // Drop the fallback buffers (they hold no data) and renumber the buffer references.
  std::vector<int> remap(buffers.size(), -1);
  json kept = json::array();
  for (size_t i = 0; i < buffers.size(); ++i) {
    const json& b = buffers[i];
    const bool fallback = b.contains("extensions") && b["extensions"].contains(kExt) &&
                          b["extensions"][kExt].value("fallback", false);
    if (fallback) continue;
    remap[i] = static_cast<int>(kept.size());
    kept.push_back(b);
  }
  for (auto& view : doc["bufferViews"]) {
    const int b = view.value("buffer", 0);
    if (b < 0 || b >= static_cast<int>(remap.size()) || remap[b] < 0)
      return core::fail(path + ": a buffer view refers to an empty " + kExt + " fallback buffer");
    view["buffer"] = remap[b];
  }
  kept[0]["byteLength"] = bin.size();
  doc["buffers"] = kept;
  listRemove(doc, "extensionsUsed", kExt);
  listRemove(doc, "extensionsRequired", kExt);

  std::string text = doc.dump();
  while (text.size() % 4) text.push_back(' ');
  while (bin.size() % 4) bin.push_back(0);
  std::vector<uint8_t> result;
  result.reserve(28 + text.size() + bin.size());
  writeU32(result, kGlbMagic);
  writeU32(result, 2);
  writeU32(result, static_cast<uint32_t>(28 + text.size() + bin.size()));
  writeU32(result, static_cast<uint32_t>(text.size()));
  writeU32(result, kChunkJson);
  result.insert(result.end(), text.begin(), text.end());
  writeU32(result, static_cast<uint32_t>(bin.size()));
  writeU32(result, kChunkBin);
  result.insert(result.end(), bin.begin(), bin.end());
  return result;
}

}  // namespace

core::Result<std::vector<uint8_t>> decodeMeshoptGlb(const std::vector<uint8_t>& glb,
                                                    const std::string& path) {
  try {
    return decode(glb, path);
  } catch (const json::exception& e) {  // a member of the wrong type, e.g. "count": "many"
    return core::fail(path + ": EXT_meshopt_compression: malformed glTF JSON (" + e.what() + ")");
  }
}

}  // namespace mimic::avatar
