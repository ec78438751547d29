// Channels between pipeline threads: a latest-wins mailbox (live) and a blocking bounded
// queue (offline replay). Both are closable: close() wakes every blocked caller so a stage
// can shut down cleanly on Ctrl-C, end of file or window close (cf. dlib's pipe).
//
// Thread safety: every member function may be called from any thread concurrently.
// Guarantees: items come out in the order they went in; an item accepted by push() is either
// delivered by pop() or counted in dropped() (mailbox only) or in skipped() (a consumer that
// asked for the newest item only: popNewestFor); after close(), push() refuses new items and
// pop() still delivers what is already inside, then reports closure.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

namespace mimic::core {

enum class PopStatus { kItem, kTimeout, kClosed };

template <class T>
class Channel {
 public:
  virtual ~Channel() = default;

  // Hands an item to the consumer. Returns false (item discarded) once the channel is closed.
  virtual bool push(T item) = 0;

  // Blocks until an item is available (returns it) or the channel is closed and drained
  // (returns nullopt).
  std::optional<T> pop() {
    T out;
    if (popUntil(out, std::chrono::steady_clock::time_point::max()) == PopStatus::kItem)
      return std::optional<T>(std::move(out));
    return std::nullopt;
  }

  // Like pop() but gives up after `timeout` (kTimeout), for loops that must also poll events.
  PopStatus popFor(T& out, std::chrono::microseconds timeout) {
    return popUntil(out, std::chrono::steady_clock::now() + timeout);
  }

  // Like popFor() but takes the newest item and discards the older ones waiting before it
  // (counted in skipped()): a display that shows only the freshest frame, as a player drops
  // stale frames. The producer is not slowed by it: a blocking queue gets its room back at once.
  PopStatus popNewestFor(T& out, std::chrono::microseconds timeout) {
    return popUntil(out, std::chrono::steady_clock::now() + timeout, /*newest=*/true);
  }

  // Refuses further pushes and wakes every blocked caller. Idempotent.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    notFull_.notify_all();
    notEmpty_.notify_all();
  }

  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }

  // Items replaced before the consumer took them (always 0 for a queue that never drops).
  uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

  // Items discarded by popNewestFor() because a newer one was waiting behind them.
  uint64_t skipped() const {
    std::lock_guard lock(mutex_);
    return skipped_;
  }

  size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }

  // Callers blocked right now in push() (queue full) or pop()/popFor() (empty): counted from
  // when they find they must wait until they are woken with what they waited for. Lets tests
  // prove a caller was blocked without sleeping.
  int waiting() const {
    std::lock_guard lock(mutex_);
    return waiting_;
  }

 protected:
  PopStatus popUntil(T& out, std::chrono::steady_clock::time_point deadline,
                     bool newest = false) {
    std::unique_lock lock(mutex_);
    auto ready = [&] { return !items_.empty() || closed_; };
    if (!ready()) {
      ++waiting_;
      const bool woken = deadline == std::chrono::steady_clock::time_point::max()
                             ? (notEmpty_.wait(lock, ready), true)
                             : notEmpty_.wait_until(lock, deadline, ready);
      --waiting_;
      if (!woken) return PopStatus::kTimeout;
    }
    if (items_.empty()) return PopStatus::kClosed;
    const size_t stale = newest ? items_.size() - 1 : 0;
    out = std::move(items_[stale]);
    items_.erase(items_.begin(), items_.begin() + static_cast<std::ptrdiff_t>(stale) + 1);
    skipped_ += stale;
    lock.unlock();
    if (stale > 0) notFull_.notify_all();
    else notFull_.notify_one();
    return PopStatus::kItem;
  }

  mutable std::mutex mutex_;
  std::condition_variable notEmpty_;
  std::condition_variable notFull_;
  std::deque<T> items_;
  bool closed_ = false;
  uint64_t dropped_ = 0;
  uint64_t skipped_ = 0;
  int waiting_ = 0;
};

// Live mode: capacity one, a new item replaces an unread one (counted in dropped()), push
// never blocks. A slow consumer therefore always gets the freshest frame and latency never
// grows ("1 in flight, 1 in queue").
template <class T>
class LatestMailbox final : public Channel<T> {
 public:
  bool push(T item) override {
    {
      std::lock_guard lock(this->mutex_);
      if (this->closed_) return false;
      if (!this->items_.empty()) {
        this->items_.clear();
        ++this->dropped_;
      }
      this->items_.push_back(std::move(item));
    }
    this->notEmpty_.notify_one();
    return true;
  }
};

// Offline mode: holds up to `capacity` items; push blocks while full, so nothing is ever
// dropped and a fast producer is paced by the consumer. Requires: capacity >= 1.
template <class T>
class BoundedQueue final : public Channel<T> {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  bool push(T item) override {
    {
      std::unique_lock lock(this->mutex_);
      auto room = [&] { return this->items_.size() < capacity_ || this->closed_; };
      if (!room()) {
        ++this->waiting_;
        this->notFull_.wait(lock, room);
        --this->waiting_;
      }
      if (this->closed_) return false;
      this->items_.push_back(std::move(item));
    }
    this->notEmpty_.notify_one();
    return true;
  }

  size_t capacity() const { return capacity_; }

 private:
  const size_t capacity_;
};

}  // namespace mimic::core
