#include "render/gl/landmark_finder.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "analysis/landmarks/face_tracker.h"
#include "render/gl/avatar_renderer.h"
#include "render/gl/gl_context.h"

namespace mimic::render {
namespace {

constexpr int kLandmarks = 68;
constexpr int kSilhouetteSearchPx = 8;  // jaw-line points on the background: nearest covered pixel

bool namedLikeEyesOrMouthInside(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  for (const char* part : {"eye", "teeth", "tooth", "tongue", "lash", "cornea", "iris", "pupil"})
    if (name.find(part) != std::string::npos) return true;
  return false;
}

struct Candidate {
  avatar::VertexRef ref;
  std::array<float, 3> world;
};

std::vector<Candidate> candidates(const avatar::AvatarModel& model,
                                  const std::vector<int>& meshes) {
  std::vector<Candidate> out;
  for (int m : meshes) {
    const avatar::Node* node = model.nodeOfMesh(m);
    if (!node) continue;  // not in the scene
    const auto& prims = model.meshes[static_cast<size_t>(m)].primitives;
    for (size_t p = 0; p < prims.size(); ++p)
      for (size_t v = 0; v < prims[p].vertexCount(); ++v)
        out.push_back({{m, static_cast<int>(p), static_cast<uint32_t>(v)},
                       avatar::transformPoint(
                           node->world, {prims[p].positions[3 * v], prims[p].positions[3 * v + 1],
                                         prims[p].positions[3 * v + 2]})});
  }
  return out;
}

double secondsSince(std::chrono::steady_clock::time_point& t) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

float distance2(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace

avatar::AvatarModel faceOnlyModel(const avatar::AvatarModel& model) {
  avatar::AvatarModel face = model;
  bool anyMorphed = false;
  std::vector<bool> morphed(model.meshes.size(), false);
  for (size_t m = 0; m < model.meshes.size(); ++m)
    for (const auto& p : model.meshes[m].primitives) morphed[m] = morphed[m] || !p.targets.empty();
  for (bool b : morphed) anyMorphed = anyMorphed || b;
  if (!anyMorphed) return face;
  for (avatar::Node& n : face.nodes)
    if (n.mesh >= 0 && !morphed[static_cast<size_t>(n.mesh)]) n.mesh = -1;
  return face;
}

std::vector<int> skinMeshes(const avatar::AvatarModel& model) {
  std::vector<int> morphed, skin;
  for (size_t m = 0; m < model.meshes.size(); ++m) {
    bool hasTargets = false;
    for (const auto& p : model.meshes[m].primitives) hasTargets |= !p.targets.empty();
    if (!hasTargets) continue;
    morphed.push_back(static_cast<int>(m));
    if (!namedLikeEyesOrMouthInside(model.meshes[m].name)) skin.push_back(static_cast<int>(m));
  }
  if (!skin.empty()) return skin;
  if (!morphed.empty()) return morphed;
  std::vector<int> all(model.meshes.size());
  for (size_t m = 0; m < all.size(); ++m) all[m] = static_cast<int>(m);
  return all;
}

core::Result<avatar::FoundLandmarks> findLandmarks(const avatar::AvatarModel& model,
                                                   const LandmarkSearchOptions& options) {
  const std::string name = std::filesystem::path(model.sourcePath).filename().string();
  auto clock = std::chrono::steady_clock::now();
  avatar::FoundLandmarks out;
  const std::vector<Candidate> skin = candidates(model, skinMeshes(model));
  if (skin.empty())
    return core::fail(model.sourcePath + ": no mesh vertices to place landmarks on");
  core::TrackerConfig trackerConfig;
  trackerConfig.landmarkModel = options.predictorPath;
  auto tracker = analysis::FaceTracker::create(trackerConfig);
  if (!tracker) return std::unexpected(tracker.error());
  out.loadSeconds = secondsSince(clock);

  // Frontal, at rest, the face framed; no background gradient (a flat backdrop helps the
  // detector), one sample per pixel so the depth read is the depth of the pixel drawn.
  RenderOptions renderOptions;
  renderOptions.framing = Framing::kFace;
  renderOptions.msaaSamples = 1;
  renderOptions.backgroundGradient = false;
  const cv::Size size(options.renderSidePx, options.renderSidePx);
  auto renderer = AvatarRenderer::create(model, size, renderOptions);
  if (!renderer) return std::unexpected(renderer.error());
  (*renderer)->render({}, HeadRotation{}, out.render);
  auto faceRenderer = AvatarRenderer::create(faceOnlyModel(model), size, renderOptions);
  if (!faceRenderer) return std::unexpected(faceRenderer.error());
  (*faceRenderer)->render({}, HeadRotation{});
  const cv::Mat depth = (*faceRenderer)->readDepth();
  out.renderSeconds = secondsSince(clock);
  const analysis::FaceObservation face = (*tracker)->track(out.render, 0, 0);
  out.detectSeconds = secondsSince(clock);
  if (face.status != analysis::TrackStatus::kOk)
    return core::fail(name + ": the 68-point face detector " + avatar::kNoFaceFound +
                      " on a frontal render of the avatar (a face that is not human-like, or not "
                      "facing +Z), so its landmark vertices cannot be found automatically; give "
                      "them in a sidecar file (" +
                      name.substr(0, name.rfind('.')) + ".landmarks.json)");
  out.detectedPx = face.landmarksPx;

  double snap = 0;
  for (int i = 0; i < kLandmarks; ++i) {
    const cv::Point2f p = analysis::toPoint2f(face.landmarksPx[static_cast<size_t>(i)]);
    // Pixel-centre coordinates (dlib) -> the pixel under the point; off the background, the
    // nearest covered pixel (a jaw-line point sits on the silhouette).
    const int px = std::clamp(static_cast<int>(std::lround(p.x)), 0, size.width - 1);
    const int py = std::clamp(static_cast<int>(std::lround(p.y)), 0, size.height - 1);
    int bx = px, by = py, best = std::numeric_limits<int>::max();
    for (int dy = -kSilhouetteSearchPx; dy <= kSilhouetteSearchPx; ++dy)
      for (int dx = -kSilhouetteSearchPx; dx <= kSilhouetteSearchPx; ++dx) {
        const int x = px + dx, y = py + dy;
        if (x < 0 || y < 0 || x >= size.width || y >= size.height) continue;
        if (depth.at<float>(y, x) >= 1.0f) continue;
        if (dx * dx + dy * dy < best) best = dx * dx + dy * dy, bx = x, by = y;
      }
    const Candidate* chosen = nullptr;
    if (best != std::numeric_limits<int>::max()) {
      const std::array<float, 3> hit =
          (*faceRenderer)->unproject(bx + 0.5f, by + 0.5f, depth.at<float>(by, bx));
      float nearest = std::numeric_limits<float>::max();
      for (const Candidate& c : skin)
        if (const float d = distance2(c.world, hit); d < nearest) nearest = d, chosen = &c;
      snap += std::sqrt(nearest);
    } else {
      // Nothing drawn near the point: the skin vertex projecting nearest to it.
      float nearest = std::numeric_limits<float>::max();
      for (const Candidate& c : skin) {
        const auto q = (*faceRenderer)->project(c.world);
        const float d =
            (q[0] - 0.5f - p.x) * (q[0] - 0.5f - p.x) + (q[1] - 0.5f - p.y) * (q[1] - 0.5f - p.y);
        if (d < nearest) nearest = d, chosen = &c;
      }
    }
    out.landmarks.push_back(chosen->ref);
  }
  out.meanSnapWorld = snap / kLandmarks;
  auto centre = [&](int from, int to) {
    std::array<float, 3> c{0, 0, 0};
    for (int i = from; i <= to; ++i) {
      const auto w = model.worldPosition(out.landmarks[static_cast<size_t>(i)]);
      for (int k = 0; k < 3; ++k) c[k] += w[k] / (to - from + 1);
    }
    return c;
  };
  out.iodWorld = std::sqrt(distance2(centre(36, 41), centre(42, 47)));
  out.pickSeconds = secondsSince(clock);
  return out;
}

avatar::LandmarkFinder glLandmarkFinder(const LandmarkSearchOptions& options) {
  return {kFinderVersion,
          [options](const avatar::AvatarModel& model) -> core::Result<avatar::FoundLandmarks> {
            auto gl = GlContext::createHidden();
            if (!gl)
              return core::fail(
                  std::filesystem::path(model.sourcePath).filename().string() +
                  ": no landmark vertices (none in the file, no sidecar), and they cannot be "
                  "found automatically without OpenGL: " +
                  gl.error().message);
            (*gl)->makeCurrent();
            auto found = findLandmarks(model, options);
            gl->reset();
            return found;
          }};
}

}  // namespace mimic::render
