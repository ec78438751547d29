// Per-frame capture costs: pixel conversion of a 640x480 camera frame, and file decoding.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "capture/pixel_convert.h"
#include "capture/video_file_source.h"

namespace {

using namespace mimic::capture;

void BM_YuyvToBgr640x480(benchmark::State& state) {
  const int width = 640, height = 480;
  std::vector<uint8_t> yuyv(size_t(width) * height * 2);
  for (size_t i = 0; i < yuyv.size(); ++i) yuyv[i] = uint8_t(i * 31 + i / 1280);
  cv::Mat out;
  for (auto _ : state) {
    auto r = yuyvToBgr(yuyv.data(), yuyv.size(), width, height, 2 * width, out);
    if (!r) state.SkipWithError(r.error().message.c_str());
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_YuyvToBgr640x480)->UseRealTime();  // cvtColor runs in parallel

void BM_MjpegDecode640x480(benchmark::State& state) {
  // A webcam-like frame: smooth gradients plus some texture, quality 80.
  cv::Mat image(480, 640, CV_8UC3);
  cv::randu(image, 0, 40);
  for (int y = 0; y < image.rows; ++y) image.row(y) += cv::Scalar(y / 2, 100, 255 - y / 2);
  cv::circle(image, {320, 240}, 120, {30, 180, 220}, cv::FILLED);
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
  cv::Mat out;
  for (auto _ : state) {
    auto r = mjpegToBgr(jpeg.data(), jpeg.size(), out);
    if (!r) state.SkipWithError(r.error().message.c_str());
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["jpeg_kB"] = double(jpeg.size()) / 1024.0;
}
BENCHMARK(BM_MjpegDecode640x480)->UseRealTime();

void BM_FileDecodeFrame(benchmark::State& state) {
  const std::string path = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
  auto source = VideoFileSource::open(path, Pacing::kFast);
  if (!source) {
    state.SkipWithError(source.error().message.c_str());
    return;
  }
  for (auto _ : state) {
    auto frame = (*source)->next();
    if (frame && !*frame) {  // end of the 72-frame clip: reopen outside the timing
      state.PauseTiming();
      source = VideoFileSource::open(path, Pacing::kFast);
      frame = (*source)->next();
      state.ResumeTiming();
    }
    if (!frame) {
      state.SkipWithError(frame.error().message.c_str());
      break;
    }
    benchmark::DoNotOptimize((*frame)->bgr.data);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FileDecodeFrame)->Unit(benchmark::kMicrosecond)->UseRealTime();  // FFmpeg threads

}  // namespace
