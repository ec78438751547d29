// YUYV and MJPEG conversion against independently computed expectations.
#include "capture/pixel_convert.h"

#include "capture/frame.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>
#include <vector>

namespace mimic::capture {
namespace {

// BT.601 limited range in double precision, written out independently of OpenCV; footroom
// luma (Y < 16) counts as black, as documented in pixel_convert.h.
cv::Vec3b bt601(int y, int u, int v) {
  const double c = 255.0 / 219.0 * (std::max(y, 16) - 16);
  const double d = u - 128;
  const double e = v - 128;
  const double r = c + 1.402 * 255.0 / 224.0 * e;
  const double g =
      c - 1.772 * 0.114 / 0.587 * 255.0 / 224.0 * d - 1.402 * 0.299 / 0.587 * 255.0 / 224.0 * e;
  const double b = c + 1.772 * 255.0 / 224.0 * d;
  auto clamp = [](double x) { return static_cast<uint8_t>(std::clamp(std::lround(x), 0L, 255L)); };
  return {clamp(b), clamp(g), clamp(r)};
}

// A YUYV image whose pixel pairs take (Y0, Y1, U, V) from `yuv(x/2, row)`.
template <class F>
std::vector<uint8_t> makeYuyv(int width, int height, int stride, F yuv) {
  std::vector<uint8_t> data(size_t(stride) * height, 0xAB);  // padding holds garbage
  for (int row = 0; row < height; ++row) {
    for (int pair = 0; pair < width / 2; ++pair) {
      auto [y0, y1, u, v] = yuv(pair, row);
      uint8_t* p = &data[size_t(row) * stride + size_t(pair) * 4];
      p[0] = uint8_t(y0);
      p[1] = uint8_t(u);
      p[2] = uint8_t(y1);
      p[3] = uint8_t(v);
    }
  }
  return data;
}

TEST(YuyvToBgr, PureColoursMatchHandComputedValues) {
  // (Y, U, V) of BT.601 limited-range white, black, red, green, blue; BGR worked out by hand
  // from the formula in pixel_convert.h (e.g. red: R = 1.164383*65 + 1.596027*112 = 254.4).
  const std::vector<std::tuple<int, int, int, cv::Vec3b>> cases = {
      {235, 128, 128, {255, 255, 255}}, {16, 128, 128, {0, 0, 0}},
      {126, 128, 128, {128, 128, 128}}, {81, 90, 240, {0, 0, 254}},
      {145, 54, 34, {1, 255, 0}},       {41, 240, 110, {255, 0, 0}},
  };
  const int width = 2 * int(cases.size());
  auto data = makeYuyv(width, 1, 2 * width, [&](int pair, int) {
    auto [y, u, v, bgr] = cases[size_t(pair)];
    return std::tuple{y, y, u, v};
  });
  cv::Mat out;
  ASSERT_TRUE(yuyvToBgr(data.data(), data.size(), width, 1, 2 * width, out));
  ASSERT_EQ(out.type(), CV_8UC3);
  for (size_t i = 0; i < cases.size(); ++i) {
    const cv::Vec3b want = std::get<3>(cases[i]);
    for (int x = 0; x < 2; ++x) {
      const cv::Vec3b got = out.at<cv::Vec3b>(0, int(2 * i) + x);
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(got[ch], want[ch], 1) << "case " << i << " channel " << ch;
      }
    }
  }
}

TEST(YuyvToBgr, GradientWithPaddedStrideMatchesIndependentFormula) {
  const int width = 640, height = 480, stride = 2 * width + 64;
  // Covers every Y, U and V value, including the out-of-range ones a camera may still send.
  auto yuv = [](int pair, int row) {
    return std::tuple{(2 * pair) % 256, (2 * pair + 1) % 256, (pair + row) % 256,
                      (3 * row + pair / 3) % 256};
  };
  auto data = makeYuyv(width, height, stride, yuv);
  cv::Mat out;
  ASSERT_TRUE(yuyvToBgr(data.data(), data.size(), width, height, stride, out));
  ASSERT_EQ(out.size(), cv::Size(width, height));
  int maxDiff = 0;
  for (int row = 0; row < height; ++row) {
    for (int x = 0; x < width; ++x) {
      auto [y0, y1, u, v] = yuv(x / 2, row);
      const cv::Vec3b want = bt601(x % 2 ? y1 : y0, u, v);
      const cv::Vec3b got = out.at<cv::Vec3b>(row, x);
      for (int ch = 0; ch < 3; ++ch) maxDiff = std::max(maxDiff, std::abs(got[ch] - want[ch]));
    }
  }
  // 1 level: OpenCV evaluates the same formula in 20-bit fixed point, rounding differs.
  EXPECT_LE(maxDiff, 1);
}

TEST(YuyvToBgr, ReusesTheOutputImage) {
  auto data = makeYuyv(64, 32, 128, [](int p, int r) { return std::tuple{p, r, 128, 128}; });
  cv::Mat out;
  ASSERT_TRUE(yuyvToBgr(data.data(), data.size(), 64, 32, 128, out));
  const uint8_t* pixels = out.data;
  ASSERT_TRUE(yuyvToBgr(data.data(), data.size(), 64, 32, 128, out));
  EXPECT_EQ(out.data, pixels);
}

TEST(YuyvToBgr, RejectsBadSizesNamingThem) {
  std::vector<uint8_t> data(1000);
  cv::Mat out;
  auto r = yuyvToBgr(data.data(), data.size(), 640, 480, 1280, out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "YUYV 640x480 (stride 1280): needs 614400 bytes, got 1000");
  r = yuyvToBgr(data.data(), data.size(), 5, 2, 10, out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "YUYV 5x2: width must be even and sizes positive");
  r = yuyvToBgr(data.data(), data.size(), 8, 2, 10, out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "YUYV 8x2: stride 10 is shorter than a row (16 bytes)");
  // The last row needs no padding: stride * (h - 1) + 2 * w is enough.
  EXPECT_TRUE(yuyvToBgr(data.data(), 20 + 16, 8, 2, 20, out));
}

cv::Mat testImage() {
  cv::Mat image(480, 640, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      image.at<cv::Vec3b>(y, x) = {uint8_t(x * 255 / 639), uint8_t(y * 255 / 479), uint8_t(128)};
    }
  }
  cv::circle(image, {320, 240}, 100, {20, 200, 240}, cv::FILLED);
  cv::rectangle(image, {40, 40}, {200, 120}, {250, 30, 30}, cv::FILLED);
  return image;
}

std::vector<uint8_t> encodeJpeg(const cv::Mat& image) {
  std::vector<uint8_t> jpeg;
  EXPECT_TRUE(cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}));
  return jpeg;
}

// Calls `visit(marker, segmentOffset, segmentLength)` for each header segment before SOS.
template <class F>
void forEachSegment(const std::vector<uint8_t>& jpeg, F visit) {
  size_t pos = 2;
  while (pos + 4 <= jpeg.size() && jpeg[pos] == 0xFF && jpeg[pos + 1] != 0xDA) {
    const size_t length = size_t(jpeg[pos + 2]) << 8 | jpeg[pos + 3];
    visit(jpeg[pos + 1], pos, length + 2);
    pos += length + 2;
  }
}

// (class << 4 | id) -> 16 counts + values, from a sequence of DHT segments.
std::map<int, std::vector<uint8_t>> huffmanTables(const std::vector<uint8_t>& jpeg) {
  std::map<int, std::vector<uint8_t>> tables;
  forEachSegment(jpeg, [&](uint8_t marker, size_t offset, size_t length) {
    if (marker != 0xC4) return;
    size_t p = offset + 4;
    while (p < offset + length) {
      const int key = jpeg[p];
      size_t count = 0;
      for (int i = 1; i <= 16; ++i) count += jpeg[p + size_t(i)];
      tables[key].assign(jpeg.begin() + long(p) + 1, jpeg.begin() + long(p + 17 + count));
      p += 17 + count;
    }
  });
  return tables;
}

TEST(MjpegToBgr, DecodesWithinJpegTolerance) {
  const cv::Mat image = testImage();
  const auto jpeg = encodeJpeg(image);
  cv::Mat out;
  ASSERT_TRUE(mjpegToBgr(jpeg.data(), jpeg.size(), out));
  ASSERT_EQ(out.size(), image.size());
  ASSERT_EQ(out.type(), CV_8UC3);
  cv::Mat diff;
  cv::absdiff(out, image, diff);
  // Quality 90 with 4:2:0 chroma: smooth areas are within a few levels; the worst pixels sit
  // on the hard colour edges, where chroma subsampling blurs over two pixels.
  EXPECT_LT(cv::mean(diff)[0], 2.0);
  EXPECT_GT(cv::PSNR(out, image), 34.0);  // measured 37.1 dB (mean error 1.3 levels)
  const uint8_t* pixels = out.data;
  ASSERT_TRUE(mjpegToBgr(jpeg.data(), jpeg.size(), out));
  EXPECT_EQ(out.data, pixels) << "the output image must be reused";
}

TEST(MjpegToBgr, DefaultTablesAreTheStandardAnnexKTables) {
  // libjpeg writes the Annex K tables unless asked to optimise; they must equal ours.
  const auto jpeg = encodeJpeg(testImage());
  const auto encoderTables = huffmanTables(jpeg);
  const auto& dht = defaultDhtSegment();
  EXPECT_EQ(dht.size(), 420u);
  std::vector<uint8_t> ours = {0xFF, 0xD8};
  ours.insert(ours.end(), dht.begin(), dht.end());
  ours.insert(ours.end(), {0xFF, 0xDA, 0x00, 0x02});
  EXPECT_EQ(huffmanTables(ours), encoderTables);
  EXPECT_EQ(encoderTables.size(), 4u);
}

TEST(MjpegToBgr, FrameWithoutHuffmanTablesStillDecodes) {
  const auto jpeg = encodeJpeg(testImage());
  ASSERT_TRUE(jpegHasHuffmanTables(jpeg.data(), jpeg.size()));
  std::vector<uint8_t> stripped(jpeg.begin(), jpeg.begin() + 2);
  size_t end = 2;
  forEachSegment(jpeg, [&](uint8_t marker, size_t offset, size_t length) {
    if (marker != 0xC4)
      stripped.insert(stripped.end(), jpeg.begin() + long(offset),
                      jpeg.begin() + long(offset + length));
    end = offset + length;
  });
  stripped.insert(stripped.end(), jpeg.begin() + long(end), jpeg.end());
  ASSERT_LT(stripped.size(), jpeg.size());
  ASSERT_FALSE(jpegHasHuffmanTables(stripped.data(), stripped.size()));

  cv::Mat reference, out;
  ASSERT_TRUE(mjpegToBgr(jpeg.data(), jpeg.size(), reference));
  ASSERT_TRUE(mjpegToBgr(stripped.data(), stripped.size(), out));
  // Same entropy data and the same tables: the decode must be bit-identical.
  EXPECT_EQ(cv::norm(out, reference, cv::NORM_INF), 0.0);
}

TEST(MjpegToBgr, CorruptDataIsAnError) {
  cv::Mat out;
  std::vector<uint8_t> garbage(100, 0x42);
  auto r = mjpegToBgr(garbage.data(), garbage.size(), out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "MJPEG frame (100 bytes): not a JPEG (no SOI marker)");

  std::vector<uint8_t> headerOnly = {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x04, 0x00, 0x00};
  headerOnly.resize(64, 0x00);
  r = mjpegToBgr(headerOnly.data(), headerOnly.size(), out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "MJPEG frame (64 bytes): cannot decode JPEG");

  // A frame cut inside its header (before the scan) cannot be decoded either.
  const auto jpeg = encodeJpeg(testImage());
  r = mjpegToBgr(jpeg.data(), 300, out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "MJPEG frame (300 bytes): cannot decode JPEG");
}

TEST(MjpegToBgr, CorruptFrameAfterAGoodOneIsStillAnError) {
  // imdecode leaves a same-sized destination untouched when it cannot read the header; the
  // previous frame must not come back as if it were the new one.
  const auto jpeg = encodeJpeg(testImage());
  cv::Mat out;
  ASSERT_TRUE(mjpegToBgr(jpeg.data(), jpeg.size(), out));
  auto r = mjpegToBgr(jpeg.data(), 300, out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "MJPEG frame (300 bytes): cannot decode JPEG");
  ASSERT_TRUE(mjpegToBgr(jpeg.data(), jpeg.size(), out));
}

TEST(DecodeImageInto, ReplacesAnImageOfAnotherSize) {
  std::vector<uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(3, 5, CV_8UC3, cv::Scalar(1, 2, 3)), png));
  cv::Mat out(40, 40, CV_8UC3, cv::Scalar::all(9));
  cv::Mat shared = out;  // a reader of the old image keeps it intact
  ASSERT_TRUE(decodeImageInto(png.data(), png.size(), out));
  EXPECT_EQ(out.size(), cv::Size(5, 3));
  EXPECT_EQ(out.at<cv::Vec3b>(2, 4), cv::Vec3b(1, 2, 3));
  EXPECT_EQ(shared.at<cv::Vec3b>(0, 0), cv::Vec3b(9, 9, 9));
}

TEST(BgrPool, RecyclesImagesOnceReleased) {
  BgrPool pool(2);
  BgrPool::Slot& a = pool.acquire();
  a.image.create(4, 4, CV_8UC3);
  Frame heldA;  // a frame downstream: the pixels and the lease
  heldA.bgr = a.image;
  heldA.lease = a.lease();
  BgrPool::Slot& b = pool.acquire();
  EXPECT_NE(&a, &b);
  b.image.create(4, 4, CV_8UC3);
  Frame heldB;
  heldB.bgr = b.image;
  heldB.lease = b.lease();
  BgrPool::Slot& overflow = pool.acquire();  // both held: a fresh, unpooled image
  EXPECT_TRUE(overflow.image.empty());
  EXPECT_FALSE(overflow.lease().holds());
  EXPECT_EQ(pool.size(), 2u);
  const uint8_t* pixelsA = heldA.bgr.data;
  heldA = Frame();
  BgrPool::Slot& again = pool.acquire();
  EXPECT_EQ(&again, &a);
  EXPECT_EQ(again.image.data, pixelsA);
}

TEST(BgrPool, AnImageIsHeldWhileALeaseOrAStrayCopyRemains) {
  BgrPool pool(1);
  BgrPool::Slot& a = pool.acquire();
  a.image.create(4, 4, CV_8UC3);
  {
    PixelLease lease = a.lease();  // a frame whose header was dropped, lease still held
    PixelLease copy = lease;       // a copy of that frame
    lease = PixelLease();
    EXPECT_NE(&pool.acquire(), &a) << "a lease remains";
  }
  EXPECT_EQ(&pool.acquire(), &a);
  cv::Mat stray = a.image;  // kept beyond its frame without a clone: the pool still waits
  EXPECT_NE(&pool.acquire(), &a);
  stray.release();
  EXPECT_EQ(&pool.acquire(), &a);
}

// The race the lease orders (run under ThreadSanitizer by scripts/test: label capture): a
// consumer thread reads a frame's pixels and drops it while the capture thread recycles images.
TEST(BgrPool, ConsumersOnAnotherThreadReleaseFramesThePoolReuses) {
  BgrPool pool(3);
  std::mutex m;
  std::condition_variable cv, space;
  std::deque<Frame> queue;
  bool done = false;
  long sum = 0;
  std::thread consumer([&] {
    for (;;) {
      std::unique_lock lock(m);
      cv.wait(lock, [&] { return done || !queue.empty(); });
      if (queue.empty()) return;
      Frame f = std::move(queue.front());
      queue.pop_front();
      lock.unlock();
      space.notify_one();
      for (int y = 0; y < f.bgr.rows; ++y) sum += f.bgr.at<cv::Vec3b>(y, 0)[0];
    }
  });
  int reused = 0;
  std::set<const uint8_t*> seen;
  for (int i = 0; i < 200; ++i) {
    BgrPool::Slot& slot = pool.acquire();
    slot.image.create(8, 8, CV_8UC3);
    slot.image.setTo(cv::Scalar::all(i % 256));  // writes the pixels a consumer read before
    reused += !seen.insert(slot.image.data).second;
    Frame f;
    f.bgr = slot.image;
    f.lease = slot.lease();
    {
      std::unique_lock lock(m);
      space.wait(lock, [&] { return queue.size() < 2; });  // bounded, as between the stages
      queue.push_back(std::move(f));
    }
    cv.notify_one();
  }
  {
    std::lock_guard lock(m);
    done = true;
  }
  cv.notify_one();
  consumer.join();
  EXPECT_GT(reused, 100) << "the pool recycled its images";
  EXPECT_GT(sum, 0);
}

}  // namespace
}  // namespace mimic::capture
