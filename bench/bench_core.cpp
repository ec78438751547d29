// Channel hand-off cost between two threads (the per-frame pipeline overhead).
#include <benchmark/benchmark.h>

#include <thread>

#include "core/channel.h"

namespace {

void BM_BoundedQueueHandoff(benchmark::State& state) {
  mimic::core::BoundedQueue<int> queue(8);
  std::thread consumer([&] {
    while (queue.pop()) {
    }
  });
  int i = 0;
  for (auto _ : state) queue.push(i++);
  queue.close();
  consumer.join();
}
BENCHMARK(BM_BoundedQueueHandoff)->UseRealTime();

void BM_MailboxPush(benchmark::State& state) {
  mimic::core::LatestMailbox<int> box;
  int i = 0;
  for (auto _ : state) box.push(i++);
  benchmark::DoNotOptimize(box.dropped());
}
BENCHMARK(BM_MailboxPush);

}  // namespace
