#include "capture/looping_source.h"

#include <gtest/gtest.h>
#include <thread>

#include "capture/video_file_source.h"

namespace mimic::capture {
namespace {

// A scripted source: `frames` frames at `fps`, timestamps starting at firstTsUs; optionally an
// error instead of the end.
class ScriptedSource final : public FrameSource {
 public:
  ScriptedSource(int frames, double fps, int64_t firstTsUs, bool failAtEnd = false)
      : frames_(frames), fps_(fps), firstTsUs_(firstTsUs), failAtEnd_(failAtEnd) {}
  core::Result<std::optional<Frame>> next() override {
    if (interrupted_) return std::nullopt;
    if (i_ == frames_) {
      if (failAtEnd_) return std::unexpected(core::Error{"clip.webm: corrupt frame"});
      return std::nullopt;
    }
    Frame f;
    f.seq = i_;
    f.timestampUs = firstTsUs_ + std::llround(i_ * 1e6 / fps_);
    ++i_;
    return f;
  }
  void interrupt() override { interrupted_ = true; }
  std::string describe() const override { return "clip.webm"; }
  double nominalFps() const override { return fps_; }
  int64_t expectedFrameCount() const override { return frames_; }

 private:
  int frames_;
  double fps_;
  int64_t firstTsUs_;
  bool failAtEnd_;
  int i_ = 0;
  bool interrupted_ = false;
};

LoopingSource::Factory scripted(int frames, double fps, int64_t firstTsUs, int* opened,
                                int failOpenAt = -1) {
  return [=]() -> core::Result<std::unique_ptr<FrameSource>> {
    ++*opened;
    if (*opened == failOpenAt) return std::unexpected(core::Error{"clip.webm: cannot open"});
    return std::make_unique<ScriptedSource>(frames, fps, firstTsUs);
  };
}

TEST(LoopingSource, PassesContinueSequenceAndTimestampsAcrossTheSeam) {
  int opened = 0;
  // 5 frames at 25 fps whose timestamps start at 8 ms (as some containers do).
  auto source = LoopingSource::open(scripted(5, 25.0, 8000, &opened), 3);
  ASSERT_TRUE(source) << source.error().message;
  EXPECT_EQ((*source)->describe(), "clip.webm (x3)");
  EXPECT_EQ((*source)->expectedFrameCount(), 15);
  std::vector<Frame> got;
  for (;;) {
    auto f = (*source)->next();
    ASSERT_TRUE(f) << f.error().message;
    if (!f->has_value()) break;
    got.push_back(std::move(**f));
  }
  EXPECT_EQ(opened, 3);
  ASSERT_EQ(got.size(), 15u);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].seq, static_cast<int64_t>(i));
    // Every interval is the nominal 40 ms, across the two seams too; the first keeps its 8 ms.
    EXPECT_EQ(got[i].timestampUs, 8000 + static_cast<int64_t>(i) * 40000) << i;
  }
  auto after = (*source)->next();
  ASSERT_TRUE(after);
  EXPECT_FALSE(after->has_value());
}

TEST(LoopingSource, OnePassIsTheSourceItself) {
  int opened = 0;
  auto source = LoopingSource::open(scripted(4, 30.0, 0, &opened), 1);
  ASSERT_TRUE(source);
  EXPECT_EQ((*source)->describe(), "clip.webm");
  int n = 0;
  while (auto f = (*source)->next()) {
    if (!f->has_value()) break;
    ++n;
  }
  EXPECT_EQ(n, 4);
  EXPECT_EQ(opened, 1);
}

TEST(LoopingSource, AFailedReopenNamesThePass) {
  int opened = 0;
  auto source = LoopingSource::open(scripted(2, 30.0, 0, &opened, /*failOpenAt=*/3), 5);
  ASSERT_TRUE(source);
  int frames = 0;
  core::Result<std::optional<Frame>> f;
  while ((f = (*source)->next()) && f->has_value()) ++frames;
  EXPECT_EQ(frames, 4);  // two passes played
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().message, "clip.webm: cannot open (re-opening for pass 3 of 5)");
}

TEST(LoopingSource, ABrokenPassIsReportedWithItsNumber) {
  auto source = LoopingSource::open(
      []() -> core::Result<std::unique_ptr<FrameSource>> {
        return std::make_unique<ScriptedSource>(3, 30.0, 0, /*failAtEnd=*/true);
      },
      2);
  ASSERT_TRUE(source);
  core::Result<std::optional<Frame>> f;
  int frames = 0;
  while ((f = (*source)->next()) && f->has_value()) ++frames;
  EXPECT_EQ(frames, 3);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().message, "clip.webm: corrupt frame (pass 1 of 2)");
}

TEST(LoopingSource, AnEmptyRecordingIsAnErrorNotASpin) {
  int opened = 0;
  auto source = LoopingSource::open(scripted(0, 30.0, 0, &opened), 100);
  ASSERT_TRUE(source);
  auto f = (*source)->next();
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().message, "clip.webm: no frames in pass 1, cannot loop");
  EXPECT_EQ(opened, 1);
}

TEST(LoopingSource, InterruptEndsAllPasses) {
  int opened = 0;
  auto source = LoopingSource::open(scripted(3, 30.0, 0, &opened), 1000);
  ASSERT_TRUE(source);
  ASSERT_TRUE((*source)->next()->has_value());
  (*source)->interrupt();
  auto f = (*source)->next();
  ASSERT_TRUE(f);
  EXPECT_FALSE(f->has_value());
  EXPECT_EQ(opened, 1);
}

// A real file twice: the second pass decodes the same images again.
TEST(LoopingSource, RealRecordingPlaysTwiceWithTheSameImages) {
  const std::string video = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";
  auto source = LoopingSource::open(
      [&]() -> core::Result<std::unique_ptr<FrameSource>> {
        auto s = VideoFileSource::open(video, Pacing::kFast);
        if (!s) return std::unexpected(s.error());
        return std::unique_ptr<FrameSource>(std::move(*s));
      },
      2);
  ASSERT_TRUE(source) << source.error().message;
  std::vector<Frame> frames;
  while (auto f = (*source)->next()) {
    ASSERT_TRUE(f) << f.error().message;
    if (!f->has_value()) break;
    frames.push_back(std::move(**f));
  }
  ASSERT_EQ(frames.size(), 144u);  // 72 frames a pass
  for (size_t i = 1; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].seq, frames[i - 1].seq + 1);
    EXPECT_GT(frames[i].timestampUs, frames[i - 1].timestampUs) << i;
  }
  EXPECT_EQ(cv::norm(frames[5].bgr, frames[72 + 5].bgr, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace mimic::capture
