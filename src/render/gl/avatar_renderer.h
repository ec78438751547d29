// Draws an AvatarModel offscreen with OpenGL 3.3 core and reads the image back.
//
// Morph targets are blended on one of two paths (RenderOptions::morph):
// - GPU: each primitive's position and normal deltas live in a texture buffer (TBO, RGB32F,
//   texel = (2 * target + {0 position, 1 normal}) * vertexCount + vertex); the vertex shader
//   adds the active (non-zero) targets, up to kMaxActiveTargets per primitive per draw (the
//   largest weights are kept when there are more).
// - CPU: sparse blending of positions and normals (cpu_morph.h) into a dynamic interleaved VBO
//   updated with glBufferSubData, only for primitives whose weights changed; no target limit.
// The default (kAuto) takes the CPU path on software OpenGL (GL_RENDERER naming llvmpipe,
// softpipe or swrast), where the vertex shader runs on the CPU as well and its loop over the
// targets for every vertex was the largest part of a frame, and the GPU path on hardware.
// Lighting is a simple skin-friendly model in linear space: hemispheric ambient, a warm wrapped
// key light with a reddish terminator (cheap subsurface look), a cool fill, a Fresnel rim and
// Blinn-Phong specular, then a filmic tone curve and sRGB encoding. MSAA: 4x on hardware, off by
// default on a software renderer (RenderOptions::msaaSamples).
//
// Requirements: a current OpenGL 3.3 core context (GlContext) on the calling thread for the
// whole lifetime of the renderer; the model outlives nothing (its data is copied to the GPU).
// Thread safety: none; use from the context's thread.
#pragma once

#include <array>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <span>
#include <string>

#include "avatar/avatar_pose.h"
#include "avatar/model/avatar_model.h"
#include "core/error.h"

namespace mimic::render {

// Head rotation in radians, applied about a pivot near the neck: yaw turns the face towards +X
// (the avatar's left, the viewer's right), pitch > 0 nods down, roll > 0 tilts the head
// counter-clockwise as the viewer sees it. Applied as R = Ry(yaw) * Rx(pitch) * Rz(roll).
using HeadRotation = avatar::HeadRotation;  // defined with AvatarPose (avatar/avatar_pose.h)

enum class Framing {
  kFace,        // the meshes that carry morph targets (the head), a little enlarged
  kWholeModel,  // everything
};

// Where morph targets are blended; kAuto: kCpu on a software renderer, kGpu otherwise.
enum class MorphPath { kAuto, kGpu, kCpu };

struct RenderOptions {
  static constexpr int kAutoSamples = -1;  // 4 on hardware, 1 (no MSAA) on a software renderer
  Framing framing = Framing::kFace;
  float fovYDeg = 20;
  float margin = 1.12f;  // frame size relative to the framed bounds
  int msaaSamples = kAutoSamples;
  MorphPath morph = MorphPath::kAuto;
  bool backgroundGradient = true;
};

// True when the current context's GL_RENDERER is a software rasteriser (llvmpipe, softpipe,
// swrast): what kAuto decides on.
bool isSoftwareRenderer();

class AvatarRenderer {
 public:
  static constexpr int kMaxActiveTargets = 64;

  // Uploads the model. Fails when a primitive's morph data exceeds the texture-buffer limit or
  // the framebuffer cannot be created.
  static core::Result<std::unique_ptr<AvatarRenderer>> create(const avatar::AvatarModel& model,
                                                              cv::Size size,
                                                              const RenderOptions& options = {});
  ~AvatarRenderer();
  AvatarRenderer(const AvatarRenderer&) = delete;
  AvatarRenderer& operator=(const AvatarRenderer&) = delete;

  // Renders with `weights` indexed like model.channels (missing entries count as 0) and
  // writes a BGR CV_8UC3 image of size() into `bgr` (reallocated only when needed).
  void render(std::span<const float> weights, const HeadRotation& head, cv::Mat& bgr);
  cv::Mat render(std::span<const float> weights, const HeadRotation& head);

  cv::Size size() const { return size_; }
  // What the automatic choices came to: "morphs on the CPU, no MSAA (llvmpipe ...)".
  std::string describe() const;
  void resize(cv::Size size);
  // Projects a rest-pose world point (model space) to pixel coordinates of the last render's
  // camera and head rotation.
  std::array<float, 2> project(const std::array<float, 3>& world) const;
  // The last render's depth buffer as CV_32FC1 of size(), row 0 at the top, window depth in
  // [0, 1] (1 = background; one sample of each pixel, not averaged). Costs a blit and a read.
  cv::Mat readDepth();
  // The rest-pose world point (model space) seen at pixel (x, y) with window depth `depth` in
  // the last render: the inverse of project() for a point on a surface.
  std::array<float, 3> unproject(float x, float y, float depth) const;

 private:
  struct Impl;
  AvatarRenderer(std::unique_ptr<Impl> impl, cv::Size size);
  std::unique_ptr<Impl> impl_;
  cv::Size size_;
};

}  // namespace mimic::render
