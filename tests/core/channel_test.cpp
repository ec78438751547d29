#include "core/channel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace mimic::core {
namespace {

using namespace std::chrono_literals;

// Waits (bounded: 10 s) until `n` callers are blocked inside the channel. The channel counts a
// caller only once it has found that it must wait, so this proves the caller was blocked.
template <class T>
bool waitForBlocked(const Channel<T>& c, int n) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (c.waiting() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::yield();
  }
  return c.waiting() == n;
}

TEST(BoundedQueue, DeliversInOrderAndNeverDrops) {
  BoundedQueue<int> queue(3);
  constexpr int kCount = 20000;
  std::thread producer([&] {
    for (int i = 0; i < kCount; ++i) ASSERT_TRUE(queue.push(i));
    queue.close();
  });
  std::vector<int> received;
  while (auto v = queue.pop()) received.push_back(*v);
  producer.join();
  ASSERT_EQ(received.size(), static_cast<size_t>(kCount));
  for (int i = 0; i < kCount; ++i) ASSERT_EQ(received[i], i);
  EXPECT_EQ(queue.dropped(), 0u);
}

TEST(BoundedQueue, PushBlocksWhileFullUntilPopped) {
  BoundedQueue<int> queue(2);
  ASSERT_TRUE(queue.push(1));
  ASSERT_TRUE(queue.push(2));
  std::atomic<bool> pushed{false};
  std::thread producer([&] {
    queue.push(3);
    pushed = true;
  });
  ASSERT_TRUE(waitForBlocked(queue, 1)) << "push into a full queue must block";
  EXPECT_FALSE(pushed.load()) << "push into a full queue must block";
  EXPECT_EQ(queue.size(), 2u);
  EXPECT_EQ(queue.pop(), 1);
  producer.join();
  EXPECT_TRUE(pushed.load());
  EXPECT_EQ(queue.waiting(), 0);
  EXPECT_EQ(queue.pop(), 2);
  EXPECT_EQ(queue.pop(), 3);
}

TEST(BoundedQueue, CloseWakesBlockedProducerAndConsumer) {
  BoundedQueue<int> full(1);
  full.push(0);
  BoundedQueue<int> empty(1);
  std::atomic<int> woken{0};
  bool pushResult = true;
  std::optional<int> popResult = 42;
  std::thread producer([&] {
    pushResult = full.push(1);
    ++woken;
  });
  std::thread consumer([&] {
    popResult = empty.pop();
    ++woken;
  });
  ASSERT_TRUE(waitForBlocked(full, 1));
  ASSERT_TRUE(waitForBlocked(empty, 1));
  EXPECT_EQ(woken.load(), 0);
  full.close();
  empty.close();
  producer.join();
  consumer.join();
  EXPECT_EQ(woken.load(), 2);
  EXPECT_FALSE(pushResult) << "push after close must be refused";
  EXPECT_FALSE(popResult.has_value());
}

TEST(BoundedQueue, ClosedQueueStillDrainsItsItems) {
  BoundedQueue<int> queue(4);
  queue.push(7);
  queue.push(8);
  queue.close();
  EXPECT_FALSE(queue.push(9));
  EXPECT_EQ(queue.pop(), 7);
  EXPECT_EQ(queue.pop(), 8);
  EXPECT_EQ(queue.pop(), std::nullopt);
}

TEST(Channel, PopForTimesOutThenSeesItemThenClosure) {
  BoundedQueue<int> queue(1);
  int out = 0;
  EXPECT_EQ(queue.popFor(out, 5ms), PopStatus::kTimeout);
  EXPECT_EQ(queue.waiting(), 0) << "a timed-out wait is no longer counted";
  queue.push(5);
  EXPECT_EQ(queue.popFor(out, 5ms), PopStatus::kItem);
  EXPECT_EQ(out, 5);
  queue.close();
  EXPECT_EQ(queue.popFor(out, 5ms), PopStatus::kClosed);
}

TEST(LatestMailbox, KeepsOnlyTheNewestAndCountsDrops) {
  LatestMailbox<int> box;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(box.push(i));
  EXPECT_EQ(box.size(), 1u);
  EXPECT_EQ(box.dropped(), 4u);
  EXPECT_EQ(box.pop(), 4);
  box.push(9);
  box.close();
  EXPECT_FALSE(box.push(10));
  EXPECT_EQ(box.pop(), 9) << "an item already inside is still delivered after close";
  EXPECT_EQ(box.pop(), std::nullopt);
}

TEST(LatestMailbox, PushNeverBlocksAndConsumerSeesIncreasingValues) {
  // A fast producer and slow consumer: every value seen is newer than the last, and
  // delivered + dropped accounts for every push.
  LatestMailbox<int> box;
  constexpr int kCount = 5000;
  std::thread producer([&] {
    for (int i = 0; i < kCount; ++i) box.push(i);
    box.close();
  });
  int last = -1;
  uint64_t delivered = 0;
  while (auto v = box.pop()) {
    EXPECT_GT(*v, last);
    last = *v;
    ++delivered;
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  }
  producer.join();
  EXPECT_EQ(last, kCount - 1) << "the newest value is never lost";
  EXPECT_EQ(delivered + box.dropped(), static_cast<uint64_t>(kCount));
}

TEST(LatestMailbox, CloseWakesWaitingConsumer) {
  LatestMailbox<int> box;
  std::optional<int> result = 1;
  std::thread consumer([&] { result = box.pop(); });
  ASSERT_TRUE(waitForBlocked(box, 1));
  box.close();
  consumer.join();
  EXPECT_FALSE(result.has_value());
  EXPECT_EQ(box.waiting(), 0);
}

}  // namespace
}  // namespace mimic::core
