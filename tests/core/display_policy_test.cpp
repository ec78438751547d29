// The window's display policy (core/display_policy.h) with Channel::popNewestFor, on synthetic
// time: a discrete-event model of the main thread taking frames from a real BoundedQueue that a
// paced source fills every period, drawing each for a set cost. No wall clock is read.
#include "core/display_policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <thread>
#include <vector>

#include "core/channel.h"

namespace mimic::core {
namespace {

using namespace std::chrono_literals;

TEST(PopNewest, TakesTheNewestAndCountsTheOlderAsSkipped) {
  BoundedQueue<int> queue(4);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(queue.push(i));
  int out = -1;
  ASSERT_EQ(queue.popNewestFor(out, 0us), PopStatus::kItem);
  EXPECT_EQ(out, 2);
  EXPECT_EQ(queue.skipped(), 2u);
  EXPECT_EQ(queue.size(), 0u);
  ASSERT_TRUE(queue.push(3));
  ASSERT_EQ(queue.popNewestFor(out, 0us), PopStatus::kItem);
  EXPECT_EQ(out, 3);
  EXPECT_EQ(queue.skipped(), 2u) << "a lone item is not skipped";
  EXPECT_EQ(queue.dropped(), 0u);
  EXPECT_EQ(queue.popNewestFor(out, 0us), PopStatus::kTimeout);
  queue.close();
  EXPECT_EQ(queue.popNewestFor(out, 0us), PopStatus::kClosed);
}

TEST(PopNewest, FreesTheRoomOfEverySkippedItemForABlockedProducer) {
  BoundedQueue<int> queue(2);
  ASSERT_TRUE(queue.push(0));
  ASSERT_TRUE(queue.push(1));
  std::thread producer([&] {
    ASSERT_TRUE(queue.push(2));  // blocks: full
    ASSERT_TRUE(queue.push(3));  // fits only if both slots came back
  });
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (queue.waiting() < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::yield();
  ASSERT_EQ(queue.waiting(), 1) << "the producer never blocked";
  int out = -1;
  ASSERT_EQ(queue.popNewestFor(out, 0us), PopStatus::kItem);
  EXPECT_EQ(out, 1);
  producer.join();
  ASSERT_EQ(queue.popNewestFor(out, 0us), PopStatus::kItem);
  EXPECT_EQ(out, 3);
  EXPECT_EQ(queue.skipped(), 2u);  // 0 and 2
}

TEST(DisplayPolicy, RefreshesAtMost60TimesASecondAndNeverBusierThanHalfTheTime) {
  DisplayPolicy p(true, 0);
  p.frameDrawn(90'000, 100'000);
  EXPECT_FALSE(p.refreshDue(100'000 + DisplayPolicy::kMinRefreshUs - 1));
  EXPECT_TRUE(p.refreshDue(100'000 + DisplayPolicy::kMinRefreshUs));
  p.refreshed(200'000, 230'000);  // a 30 ms refresh
  EXPECT_FALSE(p.refreshDue(259'999));
  EXPECT_TRUE(p.refreshDue(260'000));
}

TEST(DisplayPolicy, HoldsARefreshThatWouldOverlapTheNextFrameUnlessThatFrameIsLate) {
  DisplayPolicy p(true, 40'000);  // 25 fps
  p.refreshed(0, 10'000);         // a refresh costs 10 ms
  p.frameTaken(100'000);          // due at 100 ms: the next at 140 ms
  p.frameDrawn(100'000, 110'000);
  EXPECT_TRUE(p.refreshDue(130'000)) << "ends at 140 ms, as the next frame comes";
  EXPECT_FALSE(p.refreshDue(130'001)) << "would still run when the next frame is due";
  EXPECT_FALSE(p.refreshDue(139'999));
  EXPECT_TRUE(p.refreshDue(140'000)) << "the next frame is late: the avatar keeps moving";
  DisplayPolicy unknown(true, 0);  // no period known (a fast replay): no hold-off
  unknown.refreshed(0, 10'000);
  unknown.frameTaken(100'000);
  unknown.frameDrawn(100'000, 110'000);
  EXPECT_TRUE(unknown.refreshDue(135'000));
}

// The model: frame i is due at i * period (the paced source hands it out; its analysis is
// instant) and enters the queue as soon as there is room (a blocked capture thread pushes it
// late); the main thread takes one (the newest with skipStale), draws it for drawUs(i), and
// between frames refreshes the avatar when the policy says so (refreshUs each), else waits for
// the next frame.
struct Model {
  int64_t periodUs = 40'000;
  int frames = 250;
  std::function<int64_t(int)> drawUs = [](int) { return int64_t{50'000}; };
  int64_t refreshUs = 30'000;
};

struct Outcome {
  std::vector<int> shown;           // frame indices in the order drawn
  std::vector<int64_t> latencyUs;   // due -> drawn, per shown frame
  uint64_t skipped = 0;
  int refreshes = 0;
  int delayedByRefresh = 0;         // frames that became due while a refresh was running
  bool newestEveryTime = true;      // each frame taken was the newest due at that moment
};

Outcome simulate(const Model& m, bool skipStale) {
  BoundedQueue<int> queue(4);
  DisplayPolicy policy(skipStale, m.periodUs);
  Outcome o;
  int64_t t = 0;
  int next = 0;  // the next frame to enter the queue
  auto feed = [&] {
    while (next < m.frames && next * m.periodUs <= t && queue.size() < queue.capacity())
      queue.push(next++);
  };
  while (static_cast<int>(o.shown.size() + o.skipped) < m.frames) {
    feed();
    int item = -1;
    const PopStatus status =
        skipStale ? queue.popNewestFor(item, 0us) : queue.popFor(item, 0us);
    if (status == PopStatus::kItem) {
      const int dueNow = static_cast<int>(std::min<int64_t>(m.frames - 1, t / m.periodUs));
      if (skipStale && item != dueNow) o.newestEveryTime = false;
      policy.frameTaken(item * m.periodUs);
      const int64_t start = t;
      t += m.drawUs(item);
      policy.frameDrawn(start, t);
      o.shown.push_back(item);
      o.latencyUs.push_back(t - item * m.periodUs);
      o.skipped = queue.skipped();
      continue;
    }
    if (policy.refreshDue(t)) {
      const int64_t start = t;
      t += m.refreshUs;
      policy.refreshed(start, t);
      ++o.refreshes;
      // A frame due strictly inside the refresh waited for it.
      const int64_t firstDue = (start / m.periodUs + 1) * m.periodUs;
      if (firstDue < t && firstDue / m.periodUs < m.frames) ++o.delayedByRefresh;
      continue;
    }
    // popFor's 10 ms timeout, or the next frame's arrival, whichever comes first.
    const int64_t due = next < m.frames ? next * m.periodUs : t + 10'000;
    t = std::max(t + 1, std::min(t + 10'000, due));
  }
  return o;
}

TEST(DisplaySkip, ADrawSlowerThanTheFramePeriodShowsTheNewestWithinOnePeriodPlusOneDraw) {
  const Model m;  // 25 fps, 50 ms a draw
  const Outcome o = simulate(m, /*skipStale=*/true);
  EXPECT_EQ(o.shown.size() + o.skipped, static_cast<size_t>(m.frames)) << "shown + skipped";
  EXPECT_GT(o.skipped, 0u);
  EXPECT_TRUE(o.newestEveryTime);
  ASSERT_FALSE(o.shown.empty());
  EXPECT_EQ(o.shown.back(), m.frames - 1) << "the last frame is shown";
  EXPECT_TRUE(std::is_sorted(o.shown.begin(), o.shown.end()));
  const int64_t worst = *std::max_element(o.latencyUs.begin(), o.latencyUs.end());
  EXPECT_LE(worst, m.periodUs + 50'000);
}

TEST(DisplaySkip, WithoutSkippingTheSameDrawQueuesEveryFrameAndLatencyGrows) {
  // What headless --out does (every frame written), and what a window did before: the model
  // reproduces the ~1 s latency of a paced window replay.
  const Model m;
  const Outcome o = simulate(m, /*skipStale=*/false);
  ASSERT_EQ(o.shown.size(), static_cast<size_t>(m.frames));
  for (int i = 0; i < m.frames; ++i) ASSERT_EQ(o.shown[i], i);
  EXPECT_EQ(o.skipped, 0u);
  EXPECT_GT(o.latencyUs.back(), 20 * m.periodUs);
}

TEST(DisplaySkip, JitteryDrawsStayWithinOnePeriodPlusTheirOwnDraw) {
  Model m;
  m.drawUs = [](int i) { return int64_t{i % 3 == 0 ? 90'000 : 25'000}; };
  const Outcome o = simulate(m, true);
  EXPECT_EQ(o.shown.size() + o.skipped, static_cast<size_t>(m.frames));
  EXPECT_GT(o.skipped, 0u);
  EXPECT_TRUE(o.newestEveryTime);
  ASSERT_EQ(o.shown.back(), m.frames - 1);
  // A frame waits at most one period (then a newer one replaces it), but the last one, which
  // nothing replaces, may wait out a whole slow draw.
  for (size_t k = 0; k + 1 < o.shown.size(); ++k)
    EXPECT_LE(o.latencyUs[k], m.periodUs + m.drawUs(o.shown[k])) << "frame " << o.shown[k];
  EXPECT_LE(o.latencyUs.back(), 90'000 + m.drawUs(m.frames - 1));
}

TEST(DisplaySkip, AFastDrawShowsEveryFrameAndRefreshesNeverDelayOne) {
  // 12 ms a draw, 10 ms a refresh (the avatar panel alone): at 25 fps a refresh never fits
  // before the next frame; at 20 fps one fits between frames. In neither does a refresh run into
  // a frame's due time.
  for (const int64_t period : {40'000, 50'000}) {
    Model m;
    m.periodUs = period;
    m.drawUs = [](int) { return int64_t{12'000}; };
    m.refreshUs = 10'000;
    const Outcome o = simulate(m, true);
    ASSERT_EQ(o.shown.size(), static_cast<size_t>(m.frames));
    EXPECT_EQ(o.skipped, 0u);
    EXPECT_EQ(o.delayedByRefresh, 0) << "period " << period;
    for (int64_t l : o.latencyUs) EXPECT_EQ(l, 12'000) << "period " << period;
    if (period == 50'000) {
      EXPECT_GE(o.refreshes, m.frames - 1) << "the avatar moves between frames";
    }
  }
}

}  // namespace
}  // namespace mimic::core
