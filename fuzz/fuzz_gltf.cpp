// libFuzzer target: the glTF/GLB avatar loader (avatar::loadGltf, incl. EXT_meshopt_compression
// decoding through decodeMeshoptGlb), through a file.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "avatar/model/gltf_loader.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string path = mimic::fuzz::writeScratchFile(
      "avatar.glb", std::string_view(reinterpret_cast<const char*>(data), size));
  auto model = mimic::avatar::loadGltf(path);
  if (!model && model.error().message.empty()) __builtin_trap();
  return 0;
}
