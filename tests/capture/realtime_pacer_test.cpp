// RealtimePacer on an injected clock: when each frame is due, what a late frame and a timestamp
// going backwards get, and how interrupt() ends a wait. No wall clock is read: the fake clock
// is a counter that a "sleep" moves forward, so every expectation is exact.
#include "capture/realtime_pacer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <vector>

namespace mimic::capture {
namespace {

// A clock that stands still until the pacer sleeps; a sleep jumps to its deadline (plus
// `oversleepUs`, a scheduler waking late) and records the deadline asked for.
struct FakeClock {
  int64_t nowUs = 1'000'000;
  int64_t oversleepUs = 0;
  std::vector<int64_t> deadlinesUs;
  std::function<void()> duringSleep;  // e.g. another thread's interrupt()

  RealtimePacer::Clock clock() {
    return {[this] { return nowUs; },
            [this](int64_t deadlineUs) {
              deadlinesUs.push_back(deadlineUs);
              if (duringSleep) duringSleep();
              nowUs = std::max(nowUs, deadlineUs + oversleepUs);
            }};
  }
};

TEST(RealtimePacer, FirstFrameIsDueAtOnceAndEachNextAtItsRecordedOffset) {
  FakeClock fake;
  RealtimePacer pacer(Pacing::kRealtime, fake.clock());
  // Media time need not start at 0 (a recording's first CAP_PROP_POS_MSEC, a capture stamp).
  EXPECT_EQ(pacer.pace(5'000'000), 1'000'000);
  EXPECT_TRUE(fake.deadlinesUs.empty());
  EXPECT_EQ(pacer.pace(5'040'000), 1'040'000);
  EXPECT_EQ(pacer.pace(5'080'000), 1'080'000);
  EXPECT_EQ(fake.deadlinesUs, (std::vector<int64_t>{1'040'000, 1'080'000}));
}

TEST(RealtimePacer, ConsumerTimeCountsTowardsTheWait) {
  FakeClock fake;
  RealtimePacer pacer(Pacing::kRealtime, fake.clock());
  ASSERT_EQ(pacer.pace(0), 1'000'000);
  fake.nowUs += 30'000;  // the consumer worked 30 ms on frame 0
  EXPECT_EQ(pacer.pace(40'000), 1'040'000);
  EXPECT_EQ(fake.deadlinesUs, (std::vector<int64_t>{1'040'000}));  // due time, not now + 40 ms
}

TEST(RealtimePacer, LateFramesComeAtOnceUntilTheConsumerCaughtUp) {
  FakeClock fake;
  RealtimePacer pacer(Pacing::kRealtime, fake.clock());
  ASSERT_EQ(pacer.pace(0), 1'000'000);
  fake.nowUs += 100'000;  // the consumer stalled for 100 ms: frames at 40 and 80 ms are late
  EXPECT_EQ(pacer.pace(40'000), 1'100'000);
  EXPECT_EQ(pacer.pace(80'000), 1'100'000);
  EXPECT_TRUE(fake.deadlinesUs.empty()) << "a late frame is not waited for";
  // The origin stays: the next frame is due at its recorded offset again, not 40 ms from now.
  EXPECT_EQ(pacer.pace(120'000), 1'120'000);
  EXPECT_EQ(fake.deadlinesUs, (std::vector<int64_t>{1'120'000}));
}

TEST(RealtimePacer, OversleepDoesNotShiftTheFramesAfterIt) {
  FakeClock fake;
  fake.oversleepUs = 3'000;
  RealtimePacer pacer(Pacing::kRealtime, fake.clock());
  ASSERT_EQ(pacer.pace(0), 1'000'000);
  EXPECT_EQ(pacer.pace(40'000), 1'043'000);  // the arrival is when the sleep really ended
  EXPECT_EQ(pacer.pace(80'000), 1'083'000);
  EXPECT_EQ(fake.deadlinesUs, (std::vector<int64_t>{1'040'000, 1'080'000}));
}

TEST(RealtimePacer, TimestampGoingBackwardsIsDueAtOnce) {
  FakeClock fake;
  RealtimePacer pacer(Pacing::kRealtime, fake.clock());
  ASSERT_EQ(pacer.pace(500'000), 1'000'000);
  ASSERT_EQ(pacer.pace(540'000), 1'040'000);
  // The recorded clock jumped back, before the first frame even: no wait, origin unchanged.
  EXPECT_EQ(pacer.pace(520'000), 1'040'000);
  EXPECT_EQ(pacer.pace(100'000), 1'040'000);
  EXPECT_EQ(fake.deadlinesUs.size(), 1u);
  EXPECT_EQ(pacer.pace(580'000), 1'080'000);
  EXPECT_EQ(fake.deadlinesUs.back(), 1'080'000);
}

TEST(RealtimePacer, FastPacingNeverSleeps) {
  FakeClock fake;
  RealtimePacer pacer(Pacing::kFast, fake.clock());
  EXPECT_EQ(pacer.pace(0), 1'000'000);
  EXPECT_EQ(pacer.pace(10'000'000), 1'000'000);
  fake.nowUs = 2'000'000;
  EXPECT_EQ(pacer.pace(20'000'000), 2'000'000);
  EXPECT_TRUE(fake.deadlinesUs.empty());
}

TEST(RealtimePacer, InterruptDuringTheWaitEndsIt) {
  FakeClock fake;
  RealtimePacer pacer(Pacing::kRealtime, fake.clock());
  fake.duringSleep = [&] { pacer.interrupt(); };
  ASSERT_EQ(pacer.pace(0), 1'000'000);
  EXPECT_EQ(pacer.pace(10'000'000), std::nullopt);
  EXPECT_TRUE(pacer.interrupted());
  EXPECT_EQ(pacer.pace(10'040'000), std::nullopt);
  EXPECT_EQ(fake.deadlinesUs.size(), 1u) << "no sleep after the interrupt";
}

TEST(RealtimePacer, InterruptBeforeTheFirstFrameEndsEveryPace) {
  for (Pacing pacing : {Pacing::kRealtime, Pacing::kFast}) {
    FakeClock fake;
    RealtimePacer pacer(pacing, fake.clock());
    EXPECT_FALSE(pacer.interrupted());
    pacer.interrupt();
    pacer.interrupt();  // idempotent
    EXPECT_EQ(pacer.pace(0), std::nullopt);
    EXPECT_EQ(pacer.pace(40'000), std::nullopt);
    EXPECT_TRUE(fake.deadlinesUs.empty());
  }
}

}  // namespace
}  // namespace mimic::capture
