#include "avatar/model/gltf_read.h"

#include <cstring>
#include <fstream>
#include <vector>

#include "avatar/model/meshopt_decode.h"

namespace mimic::avatar {

core::Result<void> readGltfFile(const std::string& path, tinygltf::TinyGLTF& gltf,
                                tinygltf::Model& model, std::string* warnOut) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return core::fail(path + ": cannot open the file");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(file)),
                             std::istreambuf_iterator<char>());
  if (bytes.empty()) return core::fail(path + ": the file is empty");
  const auto slash = path.find_last_of('/');
  const std::string base = slash == std::string::npos ? "." : path.substr(0, slash);
  std::string err, warn;
  bool ok = false;
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  try {  // tinygltf throws on some malformed files (e.g. std::out_of_range, found by fuzz_gltf)
    if (binary) {
      if (glbUsesMeshopt(bytes)) {
        auto decoded = decodeMeshoptGlb(bytes, path);
        if (!decoded) return std::unexpected(decoded.error());
        bytes = std::move(*decoded);
      }
      ok = gltf.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                     static_cast<unsigned>(bytes.size()), base);
    } else {
      ok =
          gltf.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                   static_cast<unsigned>(bytes.size()), base);
    }
  } catch (const std::exception& e) {
    ok = false;
    err = e.what();
  }
  if (warnOut) *warnOut = warn;
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    for (auto& c : err)
      if (c == '\n') c = ';';
    return core::fail(path +
                      ": not a loadable glTF file: " + (err.empty() ? "unknown error" : err));
  }
  return {};
}

}  // namespace mimic::avatar
