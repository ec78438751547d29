// Frames from a recording: a video file (any container/codec FFmpeg reads, via OpenCV's
// CAP_FFMPEG backend) or an image sequence, standing in for the camera in replay and tests.
//
// Inputs accepted by open():
//   - a video file, e.g. "../shared/recordings/franck.webm";
//   - a printf pattern with one integer conversion, e.g. "frames/img_%04d.png": the first
//     index found in [0, kMaxFirstIndex] starts the sequence, which runs while consecutive
//     files exist;
//   - a directory: its .png/.jpg/.jpeg/.ppm/.bmp files (case-insensitive), sorted by name.
//   An image sequence has no recorded timing; it plays at `sequenceFps` (25 by default, the
//   PAL rate of the classic face-tracking sequences), frame i at i / fps.
//
// Timestamps (Frame::timestampUs) are media time in microseconds: CAP_PROP_POS_MSEC of each
// frame, as recorded (the first need not be 0). They are made strictly increasing: when the
// container gives a value that does not advance (OpenCV 4.6 reports 0 for the frames FFmpeg
// flushes from the decoder at the end of an H.264 stream with B-frames), the frame gets the
// previous timestamp plus one frame period (1 / nominalFps(), or 1/25 s when the file gives
// no frame rate).
//
// Pacing::kRealtime delivers frame i at (timestamp_i - timestamp_0) after the first frame was
// delivered, on CLOCK_MONOTONIC, like a camera: a consumer that falls behind gets the late
// frames at once until it has caught up (nothing is dropped). Pacing::kFast never waits.
// Both through RealtimePacer (capture/realtime_pacer.h).
//
// Errors from open():
//   "<path>: no such file"
//   "<path>: cannot open as video (<why>)", e.g. "(MP4 without a moov index: the file is
//       truncated or was never finalised)" or "(FFmpeg found no decodable video stream)"
//   "<path>: truncated: stream ended at frame 0 of <M>" (a header but no decodable frame)
//   "<pattern>: no image matches the pattern (first index tried 0 to 1000)"
//   "<dir>: no images (.png, .jpg, .jpeg, .ppm, .bmp) in the directory"
// Errors from next(), after every readable frame has been delivered:
//   "<path>: truncated: stream ended at frame <N> of <M>" — the stream stopped more than
//       kFrameCountTolerance frames short of the expected count M, and its last frame's time
//       short of M / fps by as much (a variable-rate WebM with fewer frames than duration x
//       fps, whose frames reach its end, is complete);
//   "<path>: corrupt: decoding stopped at frame <N> of <M>, but later frames are readable" —
//       as above, but a probe seek past the damage still decodes (damaged middle, intact end);
//   "<path>: cannot decode frame <N>" — FFmpeg demuxed a frame but could not convert it;
//   "<image file>: cannot read image (frame <N> of <M>)" and
//   "<image file>: image is WxH, the sequence is WxH (frame <N> of <M>)" — image sequences.
// Frame numbers are 0-based: N is the number of frames delivered before the failure.
// The expected count M is CAP_PROP_FRAME_COUNT: the stream's frame count for MP4 (exact on
// the shared recordings), and duration x fps for Matroska/WebM, which stores no count (franck
// .webm: 199.92 s x 25 = 4998, exact). A file that reports neither (a live-recorded WebM
// without a Duration element; OpenCV then reports a negative count, taken as unknown) cannot
// be checked: its last readable frame ends it normally.
// Note that FFmpeg reports a damaged middle through OpenCV the same way as a missing end; a
// file with a single keyframe damaged mid-way therefore reads as "truncated".
//
// Thread safety: as FrameSource (next() from one thread, interrupt() from any).
#pragma once

#include <memory>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "capture/frame_source.h"
#include "capture/pixel_convert.h"
#include "capture/realtime_pacer.h"

namespace mimic::capture {

class VideoFileSource final : public FrameSource {
 public:
  static constexpr double kDefaultSequenceFps = 25.0;
  static constexpr int kMaxFirstIndex = 1000;
  // FFmpeg's counts can be off by one or two on some files; shorter by more is truncation.
  static constexpr int64_t kFrameCountTolerance = 2;

  static core::Result<std::unique_ptr<VideoFileSource>> open(
      const std::string& path, Pacing pacing, double sequenceFps = kDefaultSequenceFps);

  ~VideoFileSource() override;

  core::Result<std::optional<Frame>> next() override;
  void interrupt() override;
  std::string describe() const override;
  double nominalFps() const override { return fps_; }

  // Frames the source expects to deliver (0 when unknown).
  int64_t expectedFrameCount() const { return expectedFrames_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  VideoFileSource(std::string path, Pacing pacing) : path_(std::move(path)), pacer_(pacing) {}

  core::Result<void> openVideo();
  core::Result<void> openSequence(std::vector<std::string> files);
  // Decodes the next frame into `bgr`; false at the end of the stream.
  core::Result<bool> readFrame(cv::Mat& bgr, int64_t& timestampUs);
  core::Result<bool> readVideoFrame(cv::Mat& bgr, int64_t& timestampUs);
  core::Result<void> endOfVideo();

  std::string path_;
  double fps_ = 0;
  int width_ = 0;
  int height_ = 0;
  int64_t expectedFrames_ = 0;
  std::string kind_;  // "video" or "image sequence", for describe()

  cv::VideoCapture capture_;        // video files
  std::vector<std::string> files_;  // image sequences

  BgrPool pool_;
  cv::Mat first_;  // decoded by open() to validate the input; delivered first
  PixelLease firstLease_;  // its hold on the pool's image until it is delivered
  int64_t firstTsUs_ = 0;
  bool haveFirst_ = false;
  int64_t delivered_ = 0;  // frames handed out so far (= next seq)
  int64_t lastTsUs_ = 0;
  bool finished_ = false;
  RealtimePacer pacer_;  // also holds the interrupt
};

}  // namespace mimic::capture
