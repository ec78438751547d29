// Camera pixel formats to BGR, kept apart from the V4L2 plumbing so it is testable without a
// device, plus the recycling pool that lets sources hand out frames without allocating.
//
// Colour: YUYV (YUY2, 4:2:2, byte order Y0 U Y1 V, each U/V pair shared by two pixels) is
// converted as ITU-R BT.601 *limited range* (Y in [16, 235], Cb/Cr in [16, 240]), which is
// what UVC webcams deliver:
//   R = 1.164383 (Y - 16)                      + 1.596027 (V - 128)
//   G = 1.164383 (Y - 16) - 0.391762 (U - 128) - 0.812968 (V - 128)
//   B = 1.164383 (Y - 16) + 2.017232 (U - 128)
// (1.164383 = 255/219; the chroma factors are 2 (1 - Kr) 255/224 etc. with Kr = 0.299,
// Kb = 0.114), rounded and clamped to [0, 255]. This is OpenCV's
// cvtColor(COLOR_YUV2BGR_YUYV), which uses these coefficients in 20-bit fixed point, with one
// difference: it clamps Y to >= 16 first, so footroom values (Y < 16, below black, which a
// camera should not send as picture content) are converted as Y = 16. Verified over all 2^24
// (Y, U, V) triples: within 1 level of the double-precision formula (with that Y clamp); the
// tests check pure colours and a gradient against an independent evaluation.
//
// MJPEG: each frame is a baseline JPEG. Many webcams omit the Huffman tables (no DHT
// segment) and rely on the default tables of ITU-T T.81 Annex K.3 (the AVI1/MJPEG
// convention); those are inserted before decoding. JPEG's own YCbCr is full range (JFIF).
//
// Thread safety: the free functions are re-entrant (scratch is thread-local). BgrPool is used
// by one thread (the capture thread); the images it hands out may be read from any thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "capture/pixel_lease.h"

#include "core/error.h"

namespace mimic::capture {

// Converts one YUYV image to CV_8UC3 BGR.
// Requires: width even and > 0, height > 0, bytesPerLine >= 2 * width (the driver's stride),
//   and `data` holding at least bytesPerLine * (height - 1) + 2 * width bytes; otherwise an
//   error naming the sizes, e.g. "YUYV 640x480 (stride 1280): needs 614400 bytes, got 1000".
// Guarantees: `out` is width x height CV_8UC3; when it already has that size and type its
//   pixels are overwritten in place (no allocation). The caller must not share `out` with
//   readers while it is written.
core::Result<void> yuyvToBgr(const uint8_t* data, size_t bytes, int width, int height,
                             int bytesPerLine, cv::Mat& out);

// cv::imdecode(IMREAD_COLOR | IMREAD_IGNORE_ORIENTATION) into `out`, reusing its pixels
// when the decoded image has out's size and type. Returns false when the data cannot be
// decoded; `out` then holds unspecified pixels (possibly the previous image). (Plain
// imdecode(buf, flags, &out) cannot be used for this: when the header is unreadable it returns
// `out` untouched, indistinguishable from a successful in-place decode.)
bool decodeImageInto(const uint8_t* data, size_t bytes, cv::Mat& out);

// Decodes one MJPEG frame (a JPEG, with or without DHT) to CV_8UC3 BGR.
// Errors: "MJPEG frame (N bytes): not a JPEG (no SOI marker)" or
//   "MJPEG frame (N bytes): cannot decode JPEG" when libjpeg rejects it. (A JPEG cut short
//   after a valid header still decodes, with the missing rows grey: libjpeg only warns.)
// Guarantees: `out` is reused when it already has the decoded size and type.
core::Result<void> mjpegToBgr(const uint8_t* data, size_t bytes, cv::Mat& out);

// True when the JPEG's header (the segments before the first SOS) has a DHT segment.
// Exposed for tests; returns false for data that is not a parseable JPEG header.
bool jpegHasHuffmanTables(const uint8_t* data, size_t bytes);

// The default Huffman tables of T.81 Annex K.3 as one complete DHT segment (FF C4 ...).
const std::vector<uint8_t>& defaultDhtSegment();

// Recycles BGR images: acquire() returns a slot whose image no frame holds any more, so a source
// can decode into it and hand out shallow copies (Frame::bgr, with the slot's lease in
// Frame::lease) without a per-frame allocation. An image is free again once every lease on it
// is gone (pixel_lease.h: an order ThreadSanitizer sees) and, as a safety net for a cv::Mat
// kept beyond its frame, only the pool still refers to its pixels (OpenCV's count, read only
// after the leases are gone).
// The pool grows up to `capacity` images; when all are still held downstream, acquire()
// returns a fresh, unpooled image with an empty lease (correct, just allocating).
class BgrPool {
 public:
  struct Slot {
    cv::Mat image;
    // A hold on the image for a frame that shares its pixels (empty for an unpooled image).
    PixelLease lease() const { return count ? PixelLease(count) : PixelLease(); }
    std::shared_ptr<PixelLease::Count> count;  // null for the overflow slot
  };

  explicit BgrPool(size_t capacity = 16) : capacity_(capacity) { slots_.reserve(capacity); }

  // A slot only the pool references (its image possibly empty, possibly of another size): write
  // into the image with create()-respecting code (cvtColor, imdecode, copyTo), then copy the
  // header and take a lease. The reference stays valid for the pool's lifetime.
  Slot& acquire();

  size_t size() const { return slots_.size(); }

 private:
  size_t capacity_;
  std::vector<std::unique_ptr<Slot>> slots_;  // pooled slots never move
  Slot overflow_;
};

}  // namespace mimic::capture
