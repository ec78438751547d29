#include "avatar/model/gltf_export.h"

#include "avatar/model/default_head.h"
#include "avatar/model/default_head_gltf.h"
#include "avatar/model/gltf_animation.h"

namespace mimic::avatar {

core::Result<AnimationSummary> exportGltfAnimation(const AnimationTrack& track,
                                                   const std::string& avatarPath,
                                                   const std::string& outPath) {
  tinygltf::Model model;
  if (avatarPath.empty()) {
    model = defaultHeadGltf(buildDefaultHead(), "mimic export-gltf");
  } else {
    auto loaded = loadGltfDocument(avatarPath);
    if (!loaded) return std::unexpected(loaded.error());
    model = std::move(*loaded);
  }
  auto summary = addAnimation(model, track);
  if (!summary)
    return core::fail((avatarPath.empty() ? std::string("the generated head") : avatarPath) + ": " +
                      summary.error().message);
  if (auto written = writeGlb(model, outPath); !written) return std::unexpected(written.error());
  return summary;
}

}  // namespace mimic::avatar
