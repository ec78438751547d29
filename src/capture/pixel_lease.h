// A frame's hold on a pooled image (capture::BgrPool, pixel_convert.h): the pool reuses an image
// only when no lease on it is left, so a source can decode into recycled images without racing
// the stages still reading the frames it handed out.
//
// Why not OpenCV's own reference count: cv::Mat changes it inside libopencv_core with atomics
// ThreadSanitizer does not see (Debian does not build OpenCV with TSan), so a pool that inferred
// reuse from it had no visible order with the consumers' release (a suppressed report until
// issue #27). The lease's count is mimic's own atomic: a holder's release (fetch_sub, release
// order) happens before the pool's acquire load that sees 0, and so do the holder's reads of
// the pixels and the destruction of its cv::Mat header (Frame declares its lease first, so the
// header goes first).
// Copying a lease costs an atomic increment, no allocation (the count is made once per pooled
// image). A default lease holds nothing (an unpooled image). Thread safety: a lease may be
// copied and destroyed on any thread.
#pragma once

#include <atomic>
#include <memory>

namespace mimic::capture {

class PixelLease {
 public:
  struct Count {
    std::atomic<int> holders{0};
  };
  PixelLease() = default;
  explicit PixelLease(std::shared_ptr<Count> count) : count_(std::move(count)) { take(); }
  PixelLease(const PixelLease& other) : count_(other.count_) { take(); }
  PixelLease(PixelLease&& other) noexcept = default;
  PixelLease& operator=(const PixelLease& other) {
    if (this != &other) {
      drop();
      count_ = other.count_;
      take();
    }
    return *this;
  }
  PixelLease& operator=(PixelLease&& other) noexcept {
    if (this != &other) {
      drop();
      count_ = std::move(other.count_);
    }
    return *this;
  }
  ~PixelLease() { drop(); }

  bool holds() const { return count_ != nullptr; }

 private:
  void take() {
    if (count_) count_->holders.fetch_add(1, std::memory_order_relaxed);
  }
  void drop() {
    if (count_) count_->holders.fetch_sub(1, std::memory_order_release);
    count_.reset();
  }
  std::shared_ptr<Count> count_;  // keeps the count alive if the pool goes first
};

}  // namespace mimic::capture
