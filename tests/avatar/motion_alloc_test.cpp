// MotionModels::step must not allocate (it runs on the render thread every frame).
// Counts every heap allocation of the process: all replaceable operator new forms (plain, array,
// aligned, nothrow) and the C allocator itself (malloc, calloc, realloc, aligned_alloc,
// posix_memalign, memalign), which is what Eigen's aligned_malloc and std containers end in.
// The replacements forward to glibc's __libc_* functions, so they are harmless for the other
// tests linked into this binary. A self-test shows that each path is counted.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <malloc.h>
#include <new>

#include "avatar/motion/motion_models.h"

// AddressSanitizer and ThreadSanitizer own malloc: the replacements below would bypass them (and
// run before ASan has mapped its shadow memory: the binary crashed at start-up), so in those
// trees this file is empty; the allocation check runs in the normal build.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)

namespace {
std::atomic<long> gAllocations{0};
void counted() { gAllocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

// glibc's own entry points (documented for malloc replacements that forward to it). The C
// functions are declared noexcept by glibc's headers in C++, so the definitions are too.
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);

void* malloc(size_t size) noexcept {
  counted();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) noexcept {
  counted();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) noexcept {
  counted();
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) noexcept {
  counted();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) noexcept {
  counted();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) noexcept {
  counted();
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) noexcept { __libc_free(p); }
}

namespace {
void* allocate(std::size_t size) {
  if (void* p = __libc_malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* allocateAligned(std::size_t size, std::align_val_t a) {
  if (void* p = __libc_memalign(static_cast<size_t>(a), size ? size : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) {
  counted();
  return allocate(size);
}
void* operator new[](std::size_t size) {
  counted();
  return allocate(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  counted();
  return __libc_malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  counted();
  return __libc_malloc(size ? size : 1);
}
void* operator new(std::size_t size, std::align_val_t a) {
  counted();
  return allocateAligned(size, a);
}
void* operator new[](std::size_t size, std::align_val_t a) {
  counted();
  return allocateAligned(size, a);
}
// GCC cannot see that the replaced operator new above pairs with these (-Wmismatched-new-delete).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#pragma GCC diagnostic pop

namespace mimic::avatar {
namespace {

// Keeps the compiler from eliding an allocation whose result is unused.
void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

// Allocations made by f, counted.
template <class F>
long allocationsOf(F&& f) {
  const long before = gAllocations.load();
  f();
  return gAllocations.load() - before;
}

TEST(MotionModelsAllocation, EveryAllocationPathIsCounted) {
  EXPECT_GE(allocationsOf([] {
              void* p = std::malloc(24);
              escape(p);
              std::free(p);
            }),
            1);
  EXPECT_GE(allocationsOf([] {
              void* p = nullptr;
              ASSERT_EQ(posix_memalign(&p, 64, 128), 0);
              escape(p);
              std::free(p);
            }),
            1);
  EXPECT_GE(allocationsOf([] {
              auto* p = new (std::align_val_t{64}) double[4];
              escape(p);
              ::operator delete[](p, std::align_val_t{64});
            }),
            1);
  EXPECT_GE(allocationsOf([] {
              void* p = Eigen::internal::aligned_malloc(256);  // Eigen's heap path
              escape(p);
              Eigen::internal::aligned_free(p);
            }),
            1);
  EXPECT_GE(allocationsOf([] {
              Eigen::MatrixXd m(8, 8);  // a dynamic-size Eigen temporary
              escape(m.data());
            }),
            1);
  EXPECT_GE(allocationsOf([] {
              std::vector<int> v(10);
              escape(v.data());
            }),
            1);
}

TEST(MotionModelsAllocation, StepDoesNotAllocate) {
  auto m = MotionModels::create(makeGenericDynamics(), 7);
  ASSERT_TRUE(m);
  std::vector<double> targets(m->axisCount(), 0.05), other(m->axisCount(), -0.02);
  std::vector<Eigen::Vector2d> positions(kMarkers);
  m->step(targets, 0.01);
  const long n = allocationsOf([&] {
    for (int i = 0; i < 1000; ++i) {
      m->step(i % 100 < 50 ? targets : other, 1.0 / 60.0);
      if (i % 7 == 0) m->step({}, 1.0 / 60.0);  // lost target path too
      m->markerPositions(positions);
    }
  });
  EXPECT_EQ(n, 0);
}

}  // namespace
}  // namespace mimic::avatar
#endif  // !__SANITIZE_ADDRESS__ && !__SANITIZE_THREAD__
