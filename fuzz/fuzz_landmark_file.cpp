// libFuzzer target: the avatar landmark file reader (avatar::parseLandmarkFile: the hand-written
// sidecar <avatar>.landmarks.json and the cache of found landmarks, avatar/model/landmark_file.h),
// from memory, checked against a small avatar of two meshes (named and by index, two primitives,
// few vertices) so that mesh, primitive and vertex references can be in range or out.
#include <cstddef>
#include <cstdint>
#include <string>

#include "avatar/model/landmark_file.h"

namespace {

const mimic::avatar::AvatarModel& model() {
  static const mimic::avatar::AvatarModel m = [] {
    mimic::avatar::AvatarModel a;
    for (const char* name : {"Head", "Teeth"}) {
      mimic::avatar::Mesh mesh;
      mesh.name = name;
      for (int p = 0; p < 2; ++p) {
        mimic::avatar::Primitive prim;
        prim.positions.assign(3 * 80, 0.f);  // 80 vertices
        mesh.primitives.push_back(std::move(prim));
      }
      a.meshes.push_back(std::move(mesh));
    }
    return a;
  }();
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto file = mimic::avatar::parseLandmarkFile(text, "fuzz.landmarks.json", model());
  if (!file && file.error().message.empty()) __builtin_trap();
  if (file && file->landmarks.size() != 68) __builtin_trap();  // the reader promises 68
  return 0;
}
