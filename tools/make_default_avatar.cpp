// make_default_avatar OUT.glb — writes the project's default avatar (see
// src/avatar/model/default_head.h) as a glTF 2.0 binary with tinygltf. The document itself is
// built by avatar/model/default_head_gltf.h (also what `mimic export-gltf` animates).
#include <tiny_gltf.h>

#include <cstdio>

#include "avatar/model/arkit_names.h"
#include "avatar/model/default_head.h"
#include "avatar/model/default_head_gltf.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_default_avatar OUT.glb\n");
    return 2;
  }
  const mimic::avatar::DefaultHead head = mimic::avatar::buildDefaultHead();
  tinygltf::Model model = mimic::avatar::defaultHeadGltf(head);
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToFile(&model, argv[1], true, true, false, true)) {
    std::fprintf(stderr, "make_default_avatar: cannot write %s\n", argv[1]);
    return 1;
  }
  size_t verts = 0;
  for (auto& g : head.primitives) verts += g.positions.size() / 3;
  std::printf("make_default_avatar: wrote %s (%zu vertices, %zu morph targets)\n", argv[1], verts,
              mimic::avatar::kArkitNames.size());
  return 0;
}
