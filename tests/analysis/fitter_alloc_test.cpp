// AamFitter::fit must not allocate once its scratch has seen the face (it runs on the analysis
// thread every frame). Counts both C++ operator new and malloc (Eigen's dynamic matrices and
// OpenCV's buffers allocate through malloc, not operator new): glibc's malloc is wrapped by
// symbol interposition, forwarding to __libc_malloc, so the other tests of this binary are not
// affected.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "analysis/fitting/aam_fitter.h"
#include "synthetic_face_25d.h"

// AddressSanitizer and ThreadSanitizer own malloc: the interposition below would bypass them, so
// in those trees this file is empty (the allocation check runs in the normal build).
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}

namespace {
std::atomic<long> gAllocations{0};
std::atomic<bool> gCounting{false};
void count() {
  if (gCounting.load(std::memory_order_relaxed)) gAllocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, size_t alignment, size_t n) {
  count();
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : ENOMEM;
}
void* aligned_alloc(size_t alignment, size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
}

namespace mimic::analysis {
namespace {

TEST(AamFitterAllocation, FitDoesNotAllocateInTheSteadyState) {
  const testing::SyntheticFace25D face = testing::SyntheticFace25D::make();
  const Triangles triangles = face.triangles();
  std::mt19937 rng(3);
  std::vector<AamSample> samples;
  for (int i = 0; i < 30; ++i) {
    const ShapeState s = face.randomState(rng, 15.f, 10.f);
    AamSample a;
    a.image = face.render(s, 0.f, triangles);
    a.landmarksPx = face.truth.projectLandmarks(s);
    a.shape = face.truth.frontal(s.params);
    samples.push_back(std::move(a));
  }
  const AamModel aam = buildAam(samples);
  const AamFitter fitter(aam.data(), face.truth);
  // A short "video": the head turning a little from frame to frame.
  std::vector<cv::Mat> frames;
  std::vector<ShapeState> truths;
  ShapeState s = face.randomState(rng, 5.f, 5.f);
  for (int i = 0; i < 10; ++i) {
    s.rotation = rotationFromAngles(2.f * i - 10.f, 3.f, 2.f);
    s.translation.x() += 1.f;
    truths.push_back(s);
    frames.push_back(face.render(s, 0.f, triangles));
  }
  AamFitScratch scratch;
  AamFitResult result;
  fitter.fit(frames[0], truths[0], scratch, result);  // the scratch meets the face
  ShapeState previous = result.state;
  gAllocations = 0;
  gCounting = true;
  for (int round = 0; round < 3; ++round)
    for (size_t i = 1; i < frames.size(); ++i) {
      fitter.fit(frames[i], previous, scratch, result);
      previous = result.state;
    }
  gCounting = false;
  EXPECT_EQ(gAllocations.load(), 0);
  EXPECT_GT(result.iterations, 0);
}

}  // namespace
}  // namespace mimic::analysis
#endif  // !__SANITIZE_ADDRESS__ && !__SANITIZE_THREAD__
