// The renderer's two morph paths (RenderOptions::morph): the CPU path (sparse blending uploaded
// into a dynamic VBO, cpu_morph.h, the default on software GL) must draw the same image as the
// GPU path (targets summed in the vertex shader) for a weighted pose, on the default head and a
// third-party avatar. PrimitiveMorpher is also checked without GL against a dense sum.
#include <gtest/gtest.h>

#include <cmath>

#include "avatar/model/gltf_loader.h"
#include "render/gl/avatar_renderer.h"
#include "render/gl/cpu_morph.h"
#include "render_test_support.h"

namespace mimic::render {
namespace {

using testing::GlTest;

using testing::weightsFor;

TEST(PrimitiveMorpher, BlendsLikeADenseSumAndSkipsUnchangedWeights) {
  avatar::Primitive p;
  p.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  p.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  avatar::MorphTarget a{0, {0, 0, 0, 0.5f, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0.25f, 0, 0, 0, 0}};
  avatar::MorphTarget b{2, {0, 0, 0, 0, 0, 0, 0, 0, -1}, {}};  // no normal deltas
  p.targets = {a, b};
  PrimitiveMorpher morpher(p);
  EXPECT_EQ(morpher.vertexCount(), 3u);
  EXPECT_EQ(morpher.storedEntries(), 2u);  // vertex 1 of a, vertex 2 of b

  const std::vector<float> w = {0.4f, 9.0f, -2.0f};  // channel 1 drives nothing here
  std::vector<float> out;
  ASSERT_TRUE(morpher.blend(w, out));
  ASSERT_EQ(out.size(), 18u);
  for (size_t v = 0; v < 3; ++v)
    for (int c = 0; c < 3; ++c) {
      const size_t i = 3 * v + c;
      const float position = p.positions[i] + w[0] * a.positionDelta[i] + w[2] * b.positionDelta[i];
      const float normal = p.normals[i] + w[0] * a.normalDelta[i];
      EXPECT_FLOAT_EQ(out[6 * v + c], position) << v << "," << c;
      EXPECT_FLOAT_EQ(out[6 * v + 3 + c], normal) << v << "," << c;
    }
  EXPECT_FLOAT_EQ(out[6 * 2 + 2], 2.0f);  // hand-computed: 0 + (-2) * (-1)

  out.assign(out.size(), -7.0f);
  EXPECT_FALSE(morpher.blend(w, out)) << "same weights: nothing to upload";
  EXPECT_EQ(out[0], -7.0f) << "left untouched";
  std::vector<float> other = w;
  other[1] = 0;  // a channel none of this primitive's targets uses
  EXPECT_FALSE(morpher.blend(other, out));
  other[2] = 0;
  ASSERT_TRUE(morpher.blend(other, out));
  EXPECT_FLOAT_EQ(out[6 * 2 + 2], 0.0f);
  EXPECT_FLOAT_EQ(out[6 * 1 + 0], 1.2f);  // 1 + 0.4 * 0.5
}

TEST(PrimitiveMorpher, SharedScratchOfAnotherSizeDoesNotForceAnUpload) {
  // The renderer blends every primitive into one scratch vector; its size changes between them.
  avatar::Primitive small, large;
  small.positions = {0, 0, 0};
  large.positions = {0, 0, 0, 1, 1, 1};
  small.targets = {avatar::MorphTarget{0, {1, 0, 0}, {}}};
  large.targets = {avatar::MorphTarget{0, {0, 0, 0, 0, 2, 0}, {}}};
  PrimitiveMorpher a(small), b(large);
  const std::vector<float> w = {0.5f};
  std::vector<float> scratch;
  ASSERT_TRUE(a.blend(w, scratch));
  EXPECT_FLOAT_EQ(scratch[0], 0.5f);
  ASSERT_TRUE(b.blend(w, scratch));
  EXPECT_FLOAT_EQ(scratch[6 + 1], 2.0f);  // 1 + 0.5 * 2
  EXPECT_FALSE(a.blend(w, scratch));
  EXPECT_FALSE(b.blend(w, scratch));
}

struct PathImages {
  cv::Mat gpu, cpu, rest;
};

PathImages renderBothPaths(const avatar::AvatarModel& model, const std::vector<float>& weights,
                           HeadRotation head, cv::Size size, int samples) {
  PathImages out;
  for (MorphPath path : {MorphPath::kGpu, MorphPath::kCpu}) {
    RenderOptions options;
    options.morph = path;
    options.msaaSamples = samples;
    auto r = AvatarRenderer::create(model, size, options);
    EXPECT_TRUE(r) << r.error().message;
    if (!r) return out;
    EXPECT_NE((*r)->describe().find(path == MorphPath::kCpu ? "on the CPU" : "on the GPU"),
              std::string::npos) << (*r)->describe();
    // Twice: the second render re-uses the uploaded buffers (CPU path: nothing changed).
    (*r)->render(weights, head);
    cv::Mat image = (*r)->render(weights, head).clone();
    if (path == MorphPath::kGpu) {
      out.gpu = image;
      out.rest = (*r)->render(std::vector<float>(model.channels.size(), 0.0f), head).clone();
    } else {
      out.cpu = image;
    }
  }
  return out;
}

// Fraction of pixels where any channel differs by more than `level`.
double fractionAbove(const cv::Mat& a, const cv::Mat& b, int level) {
  cv::Mat d, grey;
  cv::absdiff(a, b, d);
  d = d.reshape(1, static_cast<int>(d.total()));
  cv::reduce(d, grey, 1, cv::REDUCE_MAX);
  return static_cast<double>(cv::countNonZero(grey > level)) / grey.total();
}

// Tolerance: the two paths sum the same deltas in the same target order, in float, but the GPU
// may fuse multiply-adds, so vertices differ by rounding only: mean under 0.02 of 255 and at most
// 0.2% of the pixels off by more than 8 (silhouette pixels whose coverage flips). A real
// difference (a target missing, normals not blended) moves the mean by far more: the pose's
// own change from rest is checked to be > 1.
constexpr double kMaxMean = 0.02, kMaxFractionOff = 0.002;

TEST_F(GlTest, CpuMorphPathMatchesGpuPathOnTheDefaultHead) {
  auto m = avatar::loadGltf(testing::defaultAvatarPath());
  ASSERT_TRUE(m) << m.error().message;
  const auto w = weightsFor(*m, {{"jawOpen", 0.6f}, {"mouthSmileLeft", 0.8f},
                                 {"browDownRight", 0.5f}, {"eyeBlinkRight", 0.7f},
                                 {"cheekPuff", 0.4f}, {"eyeLookUpLeft", 1}});
  for (int samples : {1, 4}) {
    const PathImages images = renderBothPaths(*m, w, {11.46f, 5.73f, 0}, {256, 320}, samples);
    ASSERT_FALSE(images.cpu.empty() || images.gpu.empty());
    const testing::ImageDiff d = testing::diff(images.cpu, images.gpu);
    const double off = fractionAbove(images.cpu, images.gpu, 8);
    std::printf("default head, %d sample(s): mean %.4f max %.0f, %.4f%% off by > 8\n", samples,
                d.meanDiff, d.maxDiff, 100 * off);
    EXPECT_LT(d.meanDiff, kMaxMean) << samples;
    EXPECT_LE(off, kMaxFractionOff) << samples;
    EXPECT_GT(testing::diff(images.gpu, images.rest).meanDiff, 1.0) << "the pose shows";
  }
}

TEST_F(GlTest, CpuMorphPathMatchesGpuPathOnReadyPlayerMe) {
  auto m = avatar::loadGltf(MIMIC_SHARED_DIR "/avatars/rpm_brunette_arkit.glb");
  ASSERT_TRUE(m) << m.error().message;
  // Channels shared by the head, teeth and eyes (jawOpen) and head-only ones.
  const auto w = weightsFor(*m, {{"jawOpen", 0.8f}, {"mouthSmileLeft", 0.9f},
                                 {"mouthSmileRight", 0.6f}, {"eyeBlinkLeft", 1},
                                 {"browInnerUp", 0.7f}, {"eyeLookOutRight", 0.5f}});
  const PathImages images = renderBothPaths(*m, w, {-0.15f, 0, 0.05f}, {400, 400}, 1);
  ASSERT_FALSE(images.cpu.empty() || images.gpu.empty());
  const testing::ImageDiff d = testing::diff(images.cpu, images.gpu);
  const double off = fractionAbove(images.cpu, images.gpu, 8);
  std::printf("rpm: mean %.4f max %.0f, %.4f%% off by > 8\n", d.meanDiff, d.maxDiff, 100 * off);
  EXPECT_LT(d.meanDiff, kMaxMean);
  EXPECT_LE(off, kMaxFractionOff);
  EXPECT_GT(testing::diff(images.gpu, images.rest).meanDiff, 1.0) << "the pose shows";
}

}  // namespace
}  // namespace mimic::render
