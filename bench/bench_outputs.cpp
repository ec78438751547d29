// Output sinks per displayed frame: the VMC sink's write() (the bundle's 71 floats rewritten in
// place and one send(2) of its 3,056 bytes to a loopback socket that nobody reads, so the kernel
// drops what overflows and send never fails) and the VRM presets alone.
#include <arpa/inet.h>
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "app/outputs/vmc_sink.h"
#include "app/outputs/vrm_presets.h"

namespace {

void BM_VmcSinkWrite(benchmark::State& state) {
  const int rx = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  ::bind(rx, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::getsockname(rx, reinterpret_cast<sockaddr*>(&a), &n);
  auto sink = mimic::app::VmcSink::open("127.0.0.1:" + std::to_string(ntohs(a.sin_port)));
  if (!sink) {
    state.SkipWithError(sink.error().message.c_str());
    ::close(rx);
    return;
  }
  std::array<float, 52> w{};
  mimic::avatar::AvatarPose pose;
  mimic::analysis::ExpressionReading reading;
  int64_t i = 0;
  for (auto _ : state) {
    w[i % 52] = static_cast<float>(i % 100) * 0.01f;
    pose.head.yawDeg = static_cast<float>(i % 30);
    mimic::app::SinkFrame f;
    f.seq = i;
    f.timestampUs = i * 33'333;
    f.pose = &pose;
    f.arkit = w;
    f.reading = &reading;
    benchmark::DoNotOptimize((*sink)->write(f));
    ++i;
  }
  ::close(rx);
}
BENCHMARK(BM_VmcSinkWrite);

void BM_VrmPresets(benchmark::State& state) {
  std::array<float, 52> w{};
  for (size_t k = 0; k < w.size(); ++k) w[k] = static_cast<float>(k) / 64.f;
  for (auto _ : state) {
    w[0] += 1e-7f;
    benchmark::DoNotOptimize(mimic::app::vrmPresets(w, "joy", 0.5f));
  }
}
BENCHMARK(BM_VrmPresets);

}  // namespace
