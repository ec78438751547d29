// MotionModels::step must not allocate (it runs on the render thread every frame).
// Counts global operator new calls; the replacement forwards to malloc, so it is harmless for
// the other tests linked into this binary.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "avatar/motion/motion_models.h"

namespace {
std::atomic<long> gAllocations{0};
}

void* operator new(std::size_t size) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
// GCC cannot see that the replaced operator new above pairs with these (-Wmismatched-new-delete).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace mimic::avatar {
namespace {

TEST(MotionModelsAllocation, StepDoesNotAllocate) {
  auto m = MotionModels::create(makeGenericDynamics(), 7);
  ASSERT_TRUE(m);
  std::vector<double> targets(m->axisCount(), 0.05), other(m->axisCount(), -0.02);
  std::vector<Eigen::Vector2d> positions(kMarkers);
  m->step(targets, 0.01);
  const long before = gAllocations.load();
  for (int i = 0; i < 1000; ++i) {
    m->step(i % 100 < 50 ? targets : other, 1.0 / 60.0);
    if (i % 7 == 0) m->step({}, 1.0 / 60.0);  // lost target path too
    m->markerPositions(positions);
  }
  EXPECT_EQ(gAllocations.load() - before, 0);
}

}  // namespace
}  // namespace mimic::avatar
