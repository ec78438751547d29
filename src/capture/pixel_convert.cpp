#include "capture/pixel_convert.h"

#include <fmt/format.h>

#include <array>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace mimic::capture {
namespace {

// ITU-T T.81 Annex K.3 tables (K.3.3.1 DC, K.3.3.2 AC): 16 code-length counts, then values.
constexpr std::array<uint8_t, 16> kDcLumaBits = {0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0};
constexpr std::array<uint8_t, 16> kDcChromaBits = {0, 3, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0};
constexpr std::array<uint8_t, 12> kDcValues = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
constexpr std::array<uint8_t, 16> kAcLumaBits = {0, 2, 1, 3, 3, 2, 4, 3, 5, 5, 4, 4, 0, 0, 1, 0x7d};
constexpr std::array<uint8_t, 162> kAcLumaValues = {
    0x01, 0x02, 0x03, 0x00, 0x04, 0x11, 0x05, 0x12, 0x21, 0x31, 0x41, 0x06, 0x13, 0x51, 0x61,
    0x07, 0x22, 0x71, 0x14, 0x32, 0x81, 0x91, 0xa1, 0x08, 0x23, 0x42, 0xb1, 0xc1, 0x15, 0x52,
    0xd1, 0xf0, 0x24, 0x33, 0x62, 0x72, 0x82, 0x09, 0x0a, 0x16, 0x17, 0x18, 0x19, 0x1a, 0x25,
    0x26, 0x27, 0x28, 0x29, 0x2a, 0x34, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44, 0x45,
    0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63, 0x64,
    0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a, 0x83,
    0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97, 0x98, 0x99,
    0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5, 0xb6,
    0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3,
    0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe1, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8,
    0xe9, 0xea, 0xf1, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa};
constexpr std::array<uint8_t, 16> kAcChromaBits = {0, 2, 1, 2, 4, 4, 3, 4,
                                                   7, 5, 4, 4, 0, 1, 2, 0x77};
constexpr std::array<uint8_t, 162> kAcChromaValues = {
    0x00, 0x01, 0x02, 0x03, 0x11, 0x04, 0x05, 0x21, 0x31, 0x06, 0x12, 0x41, 0x51, 0x07, 0x61,
    0x71, 0x13, 0x22, 0x32, 0x81, 0x08, 0x14, 0x42, 0x91, 0xa1, 0xb1, 0xc1, 0x09, 0x23, 0x33,
    0x52, 0xf0, 0x15, 0x62, 0x72, 0xd1, 0x0a, 0x16, 0x24, 0x34, 0xe1, 0x25, 0xf1, 0x17, 0x18,
    0x19, 0x1a, 0x26, 0x27, 0x28, 0x29, 0x2a, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44,
    0x45, 0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63,
    0x64, 0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a,
    0x82, 0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97,
    0x98, 0x99, 0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4,
    0xb5, 0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca,
    0xd2, 0xd3, 0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7,
    0xe8, 0xe9, 0xea, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa};

std::vector<uint8_t> buildDefaultDht() {
  std::vector<uint8_t> segment = {0xFF, 0xC4, 0, 0};
  auto addTable = [&](uint8_t classAndId, const auto& bits, const auto& values) {
    segment.push_back(classAndId);  // high nibble: 0 = DC, 1 = AC; low nibble: table id
    segment.insert(segment.end(), bits.begin(), bits.end());
    segment.insert(segment.end(), values.begin(), values.end());
  };
  addTable(0x00, kDcLumaBits, kDcValues);
  addTable(0x10, kAcLumaBits, kAcLumaValues);
  addTable(0x01, kDcChromaBits, kDcValues);
  addTable(0x11, kAcChromaBits, kAcChromaValues);
  const size_t length = segment.size() - 2;  // the length field counts itself, not the marker
  segment[2] = static_cast<uint8_t>(length >> 8);
  segment[3] = static_cast<uint8_t>(length & 0xFF);
  return segment;
}

struct JpegHeaderScan {
  bool valid = false;  // SOI, well-formed segments, and an SOS reached
  bool hasDht = false;
  size_t sosOffset = 0;  // offset of the FF DA marker
};

// Walks the marker segments up to the first SOS; only headers are touched, never entropy data.
JpegHeaderScan scanJpegHeader(const uint8_t* data, size_t bytes) {
  JpegHeaderScan scan;
  if (bytes < 4 || data[0] != 0xFF || data[1] != 0xD8) return scan;
  size_t pos = 2;
  while (pos + 1 < bytes) {
    if (data[pos] != 0xFF) return scan;
    size_t markerPos = pos;
    while (pos < bytes && data[pos] == 0xFF) ++pos;  // fill bytes may precede a marker
    if (pos >= bytes) return scan;
    const uint8_t marker = data[pos++];
    if (marker == 0xDA) {
      scan.valid = true;
      scan.sosOffset = markerPos;
      return scan;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length field
    if (marker == 0xD9 || pos + 2 > bytes) return scan;                  // EOI before SOS
    const size_t length = (size_t{data[pos]} << 8) | data[pos + 1];
    if (length < 2) return scan;
    if (marker == 0xC4) scan.hasDht = true;
    pos += length;
  }
  return scan;
}

// Offers the donor's pixel buffer to the first Mat::create() of the donor's size and type, so
// a decoder writing into an *empty* target fills the donor's pixels; when the decoder fails
// before allocating, the target simply stays empty.
class ReuseAllocator final : public cv::MatAllocator {
 public:
  explicit ReuseAllocator(const cv::Mat& donor) : donor_(donor) {}

  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                         cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    if (!used_ && data == nullptr && dims == 2 && donor_.u != nullptr && donor_.dims == 2 &&
        sizes[0] == donor_.rows && sizes[1] == donor_.cols && type == donor_.type() &&
        donor_.isContinuous() && donor_.data == donor_.u->data) {
      used_ = true;
      step[1] = donor_.elemSize();
      step[0] = step[1] * size_t(donor_.cols);
      return donor_.u;  // Mat::create adds the reference; currAllocator stays the donor's
    }
    return std()->allocate(dims, sizes, type, data, step, flags, usage);
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return std()->allocate(u, flags, usage);
  }
  void deallocate(cv::UMatData* u) const override { std()->deallocate(u); }

 private:
  static cv::MatAllocator* std() { return cv::Mat::getStdAllocator(); }
  const cv::Mat& donor_;
  mutable bool used_ = false;
};

}  // namespace

bool decodeImageInto(const uint8_t* data, size_t bytes, cv::Mat& out) {
  if (data == nullptr || bytes == 0) return false;
  const cv::Mat buffer(1, static_cast<int>(bytes), CV_8U, const_cast<uint8_t*>(data));
  ReuseAllocator reuse(out);
  cv::Mat target;
  target.allocator = &reuse;
  bool ok = false;
  try {
    cv::imdecode(buffer, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION, &target);
    ok = !target.empty() && target.type() == CV_8UC3;
  } catch (const cv::Exception&) {
    ok = false;
  }
  target.allocator = nullptr;  // the allocator dies with this call; copies must not see it
  if (ok) out = target;
  return ok;
}

const std::vector<uint8_t>& defaultDhtSegment() {
  static const std::vector<uint8_t> segment = buildDefaultDht();
  return segment;
}

bool jpegHasHuffmanTables(const uint8_t* data, size_t bytes) {
  const JpegHeaderScan scan = scanJpegHeader(data, bytes);
  return scan.valid && scan.hasDht;
}

core::Result<void> yuyvToBgr(const uint8_t* data, size_t bytes, int width, int height,
                             int bytesPerLine, cv::Mat& out) {
  if (width <= 0 || height <= 0 || width % 2 != 0) {
    return core::fail(
        fmt::format("YUYV {}x{}: width must be even and sizes positive", width, height));
  }
  if (bytesPerLine < 2 * width) {
    return core::fail(fmt::format("YUYV {}x{}: stride {} is shorter than a row ({} bytes)", width,
                                  height, bytesPerLine, 2 * width));
  }
  const size_t needed = size_t(bytesPerLine) * size_t(height - 1) + size_t(2 * width);
  if (data == nullptr || bytes < needed) {
    return core::fail(fmt::format("YUYV {}x{} (stride {}): needs {} bytes, got {}", width, height,
                                  bytesPerLine, needed, bytes));
  }
  // The Mat header only wraps the driver's buffer; cvtColor writes into `out` in place when
  // its size and type already match.
  const cv::Mat yuyv(height, width, CV_8UC2, const_cast<uint8_t*>(data), size_t(bytesPerLine));
  cv::cvtColor(yuyv, out, cv::COLOR_YUV2BGR_YUYV);
  return {};
}

core::Result<void> mjpegToBgr(const uint8_t* data, size_t bytes, cv::Mat& out) {
  if (data == nullptr || bytes < 2 || data[0] != 0xFF || data[1] != 0xD8) {
    return core::fail(fmt::format("MJPEG frame ({} bytes): not a JPEG (no SOI marker)", bytes));
  }
  const uint8_t* jpeg = data;
  size_t jpegBytes = bytes;
  const JpegHeaderScan scan = scanJpegHeader(data, bytes);
  if (scan.valid && !scan.hasDht) {
    // Splice the default tables in just before SOS (any position before SOS is legal); the
    // scratch buffer keeps its capacity, so steady-state frames do not allocate.
    thread_local std::vector<uint8_t> scratch;
    const auto& dht = defaultDhtSegment();
    scratch.resize(bytes + dht.size());
    std::memcpy(scratch.data(), data, scan.sosOffset);
    std::memcpy(scratch.data() + scan.sosOffset, dht.data(), dht.size());
    std::memcpy(scratch.data() + scan.sosOffset + dht.size(), data + scan.sosOffset,
                bytes - scan.sosOffset);
    jpeg = scratch.data();
    jpegBytes = scratch.size();
  }
  if (!decodeImageInto(jpeg, jpegBytes, out)) {
    return core::fail(fmt::format("MJPEG frame ({} bytes): cannot decode JPEG", bytes));
  }
  return {};
}

BgrPool::Slot& BgrPool::acquire() {
  for (const std::unique_ptr<Slot>& slot : slots_) {
    // No lease left (the acquire load orders this after every holder's release), and no stray
    // cv::Mat copy of the pixels either (read only then: the holders' decrements of OpenCV's
    // count happened before their leases went).
    if (slot->count->holders.load(std::memory_order_acquire) != 0) continue;
    const cv::Mat& image = slot->image;
    if (image.u == nullptr || __atomic_load_n(&image.u->refcount, __ATOMIC_ACQUIRE) == 1)
      return *slot;
  }
  if (slots_.size() < capacity_) {
    slots_.push_back(std::make_unique<Slot>());
    slots_.back()->count = std::make_shared<PixelLease::Count>();
    return *slots_.back();
  }
  overflow_.image = cv::Mat();
  return overflow_;
}

}  // namespace mimic::capture
