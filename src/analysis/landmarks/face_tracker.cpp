#include "analysis/landmarks/face_tracker.h"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/serialize.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace mimic::analysis {
namespace {

// Points that anchor the carried-over box: jaw, brows, nose, eyes. The mouth is left out
// because it moves most with expression while the detector's box hardly does. Chosen by
// simulating the carry-over against dlib-direct on the shared recordings: 0-47 agreed best
// overall (mean 0.49 px on single_face_smile, 1.58 on lp_d18_mouth_laugh, 1.44 on
// pexels_langer); all 68 points, or eyes and nose only, were up to 15% worse.
constexpr int kAnchorFirst = 0;
constexpr int kAnchorLast = 47;

// A face seen this recently (frames) decides which face a full-frame detection takes.
constexpr int kHistoryFrames = 30;

// Validation region: a square this many face boxes wide around the face, resampled so
// that the face box is about kRoiFacePx (the detector's window is 80 px; 120 leaves margin
// for the pyramid's 5/6 steps and is cheap: the region is ~240x240 px). Agreement with
// dlib-direct was the same (0.73-0.80 px on single_face_smile) for 100, 120, 160 px and
// for the native scale.
constexpr float kRoiSideFactor = 2.0f;
constexpr float kRoiFacePx = 120.0f;
constexpr float kRoiMaxUpscale = 3.0f;

// Sanity limits for the carried-over box. Real faces at 25-30 fps change size by a few
// percent and move a fraction of their size per frame; the predictor's shape shrinking or
// growing away from the detector's size (e.g. on a face sliding out of view, where it
// squeezes the shape into what is left) means the box no longer holds a face. A box that
// is partly outside the image is checked too: dlib's detector needs the whole face.
constexpr float kMaxSideRatio = 1.3f;    // vs the previous frame's and the detection's box
constexpr float kMaxCentreShift = 0.5f;  // in previous box sides
constexpr float kMinInsideFraction = 0.9f;
// A face found by validation must be this close (in box sides) to the tracked box.
constexpr float kMaxMatchDistance = 0.5f;

// Small frames with no face are tried again upsampled to the detection budget, at most by
// kMaxUpsample, and only when that gains at least kMinUpsample.
constexpr float kMaxUpsample = 2.0f;
constexpr float kMinUpsample = 1.25f;

// Where a detector box sits relative to the landmarks it produced: centre offset and size
// in units of the anchor points' RMS radius (a similarity relation without rotation,
// since the detector's boxes are axis-aligned too).
struct BoxRelation {
  float dx = 0, dy = 0, width = 0, height = 0;
};

struct Anchor {
  cv::Point2f centre;
  float scale = 0;
};

Anchor anchorOf(const Shape68& points) {
  constexpr float kCount = kAnchorLast - kAnchorFirst + 1;
  cv::Point2f centre(0, 0);
  for (int i = kAnchorFirst; i <= kAnchorLast; ++i) centre += toPoint2f(points[i]);
  centre *= 1.0f / kCount;
  float sumSquares = 0;
  for (int i = kAnchorFirst; i <= kAnchorLast; ++i) {
    const cv::Point2f d = toPoint2f(points[i]) - centre;
    sumSquares += d.dot(d);
  }
  return {centre, std::sqrt(sumSquares / kCount)};
}

// Boxes are Rect2f(left, top, width, height) of dlib's inclusive pixel rectangles, so the
// centre is left + (width - 1) / 2 in 0-based pixel-centre coordinates.
cv::Point2f centreOf(const cv::Rect2f& box) {
  return {box.x + (box.width - 1) * 0.5f, box.y + (box.height - 1) * 0.5f};
}

cv::Rect2f boxAround(cv::Point2f centre, float width, float height) {
  return {centre.x - (width - 1) * 0.5f, centre.y - (height - 1) * 0.5f, width, height};
}

float sideOf(const cv::Rect2f& box) { return std::sqrt(box.width * box.height); }

BoxRelation relationOf(const cv::Rect2f& box, const Shape68& points) {
  const Anchor anchor = anchorOf(points);
  const cv::Point2f centre = centreOf(box);
  return {(centre.x - anchor.centre.x) / anchor.scale, (centre.y - anchor.centre.y) / anchor.scale,
          box.width / anchor.scale, box.height / anchor.scale};
}

cv::Rect2f applyRelation(const BoxRelation& relation, const Shape68& points) {
  const Anchor anchor = anchorOf(points);
  const cv::Point2f centre(anchor.centre.x + relation.dx * anchor.scale,
                           anchor.centre.y + relation.dy * anchor.scale);
  return boxAround(centre, relation.width * anchor.scale, relation.height * anchor.scale);
}

dlib::rectangle toDlib(const cv::Rect2f& box) {
  const long left = std::lround(box.x);
  const long top = std::lround(box.y);
  return {left, top, left + std::max(1L, std::lround(box.width)) - 1,
          top + std::max(1L, std::lround(box.height)) - 1};
}

cv::Rect2f fromDlib(const dlib::rectangle& r) {
  return {static_cast<float>(r.left()), static_cast<float>(r.top()), static_cast<float>(r.width()),
          static_cast<float>(r.height())};
}

// Fraction of the box's area (pixel footprints, i.e. edges at +-0.5) inside the image.
float insideFraction(const cv::Rect2f& box, cv::Size image) {
  const cv::Rect2f footprint(box.x - 0.5f, box.y - 0.5f, box.width, box.height);
  const cv::Rect2f bounds(-0.5f, -0.5f, static_cast<float>(image.width),
                          static_cast<float>(image.height));
  const float area = footprint.area();
  return area > 0 ? (footprint & bounds).area() / area : 0.0f;
}

// dlib's messages may span lines; an Error is one line.
std::string oneLine(const std::string& text) {
  std::string out;
  bool space = false;
  for (const char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

}  // namespace

struct FaceTracker::Impl {
  Impl(const core::TrackerConfig& trackerConfig, dlib::shape_predictor&& model)
      : config(trackerConfig), detector(frontalFaceDetector()), predictor(std::move(model)) {}

  // dlib decodes its built-in detector from an embedded string, which takes about a
  // second; later trackers copy the first one's (read-only, so safe across threads).
  static const dlib::frontal_face_detector& frontalFaceDetector() {
    static const dlib::frontal_face_detector prototype = dlib::get_frontal_face_detector();
    return prototype;
  }

  FaceObservation track(const cv::Mat& bgr, int64_t seq, int64_t timestampUs);
  void reset() {
    tracking = false;
    seen = false;
    framesSinceSeen = 0;
  }

  int detectFullFrame(const cv::Mat& bgr);
  int detectAround(const cv::Mat& bgr, const cv::Rect2f& around);
  void detectIn(const cv::Rect& region, float scale);
  void fit(const dlib::cv_image<dlib::bgr_pixel>& image, const cv::Rect2f& box,
           FaceObservation& obs);
  // After a detection: remember how its box relates to the landmarks it gave.
  void startTrack() {
    relation = relationOf(box, landmarks);
    detectedSide = sideOf(box);
    framesSinceDetector = 0;
  }
  void loseTrack() {
    tracking = false;
    framesSinceSeen = 1;
  }
  bool plausible(const cv::Rect2f& carried, cv::Size image) const;
  int nearestFace(const cv::Rect2f& to, float maxDistance) const;
  int largestFace() const;

  core::TrackerConfig config;
  dlib::frontal_face_detector detector;  // non-const: keeps its HOG pyramid between calls
  dlib::shape_predictor predictor;

  // Scratch, reused so that steady-state frames allocate nothing here (dlib's detector
  // and predictor still allocate small buffers internally).
  cv::Mat gray;       // frame-sized; only the detected region is converted
  cv::Mat resampled;  // backing store for resampled detector input (grows, never shrinks)
  std::vector<dlib::rect_detection> detections;
  std::vector<cv::Rect2f> faces;  // this frame's detector boxes in frame pixels

  // The track.
  bool tracking = false;
  Shape68 landmarks = zeroShape68();  // previous frame's
  cv::Rect2f box;          // the previous frame's predictor box
  BoxRelation relation;    // from the last detection
  float detectedSide = 0;  // of the last detection's box
  int framesSinceDetector = 0;

  // Where the face was last seen, for choosing among faces after a loss.
  bool seen = false;
  cv::Rect2f lastSeenBox;
  int framesSinceSeen = 0;
};

FaceObservation FaceTracker::Impl::track(const cv::Mat& bgr, int64_t seq, int64_t timestampUs) {
  assert(!bgr.empty() && bgr.type() == CV_8UC3 && "FaceTracker::track needs a BGR CV_8UC3 image");
  FaceObservation obs;
  obs.seq = seq;
  obs.timestampUs = timestampUs;
  // The predictor samples the colour frame in place; dlib's grey value of a colour pixel is
  // (r+g+b)/3, as when dlib is run directly on the colour image.
  const dlib::cv_image<dlib::bgr_pixel> image(bgr);

  if (!tracking) {
    obs.detectorRan = true;
    obs.facesDetected = detectFullFrame(bgr);
    if (faces.empty()) {
      if (seen) ++framesSinceSeen;
      return obs;
    }
    const bool recent = seen && framesSinceSeen <= kHistoryFrames;
    const int pick =
        recent ? nearestFace(lastSeenBox, std::numeric_limits<float>::infinity()) : largestFace();
    fit(image, faces[pick], obs);
    startTrack();
    return obs;
  }

  ++framesSinceDetector;
  const cv::Rect2f carried = applyRelation(relation, landmarks);
  const bool sane = plausible(carried, bgr.size());
  if (sane && framesSinceDetector < config.redetectInterval) {
    fit(image, carried, obs);
    return obs;
  }

  // Validate: is there still a face where we think it is? (Around the last good box when
  // the carried-over one is implausible.)
  const cv::Rect2f reference = sane ? carried : box;
  obs.detectorRan = true;
  obs.facesDetected = detectAround(bgr, reference);
  const int pick = nearestFace(reference, kMaxMatchDistance);
  if (pick < 0) {
    loseTrack();
    return obs;
  }
  fit(image, faces[pick], obs);
  startTrack();
  return obs;
}

int FaceTracker::Impl::detectFullFrame(const cv::Mat& bgr) {
  faces.clear();
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  const cv::Rect whole(0, 0, bgr.cols, bgr.rows);
  const float longSide = static_cast<float>(std::max(bgr.cols, bgr.rows));
  const float budget = static_cast<float>(config.detectMaxSidePx);
  const float scale = std::min(1.0f, budget / longSide);
  detectIn(whole, scale);
  if (faces.empty() && scale == 1.0f) {
    const float up = std::min(kMaxUpsample, budget / longSide);
    if (up >= kMinUpsample) detectIn(whole, up);
  }
  return static_cast<int>(faces.size());
}

int FaceTracker::Impl::detectAround(const cv::Mat& bgr, const cv::Rect2f& around) {
  faces.clear();
  const float side = sideOf(around);
  const cv::Point2f centre = centreOf(around);
  const float half = side * kRoiSideFactor * 0.5f;
  const cv::Rect wanted(cvRound(centre.x - half), cvRound(centre.y - half), cvRound(2 * half),
                        cvRound(2 * half));
  const cv::Rect region = wanted & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (region.width < 8 || region.height < 8) return 0;
  gray.create(bgr.size(), CV_8UC1);  // no-op for a same-sized frame
  cv::Mat grayRegion = gray(region);
  cv::cvtColor(bgr(region), grayRegion, cv::COLOR_BGR2GRAY);
  detectIn(region, std::min(kRoiMaxUpscale, kRoiFacePx / side));
  return static_cast<int>(faces.size());
}

// Runs the detector on gray(region) resampled by `scale` and appends the boxes of at least
// minFacePx, mapped back to frame pixels, to `faces`.
void FaceTracker::Impl::detectIn(const cv::Rect& region, float scale) {
  cv::Mat input = gray(region);
  float scaleX = 1.0f;
  float scaleY = 1.0f;
  if (scale != 1.0f) {
    const cv::Size size(std::max(1, cvRound(region.width * scale)),
                        std::max(1, cvRound(region.height * scale)));
    if (resampled.cols < size.width || resampled.rows < size.height) {
      resampled.create(std::max(resampled.rows, size.height), std::max(resampled.cols, size.width),
                       CV_8UC1);
    }
    cv::Mat target = resampled(cv::Rect(0, 0, size.width, size.height));
    cv::resize(input, target, size, 0, 0, scale < 1.0f ? cv::INTER_AREA : cv::INTER_LINEAR);
    input = target;
    scaleX = static_cast<float>(size.width) / region.width;
    scaleY = static_cast<float>(size.height) / region.height;
  }
  detector(dlib::cv_image<unsigned char>(input), detections);
  for (const dlib::rect_detection& detection : detections) {
    const cv::Rect2f scaled = fromDlib(detection.rect);
    const cv::Point2f c = centreOf(scaled);
    // Pixel centres map as (x + 0.5) / s - 0.5 between a resampled image and its source.
    const cv::Point2f centre((c.x + 0.5f) / scaleX - 0.5f + region.x,
                             (c.y + 0.5f) / scaleY - 0.5f + region.y);
    const cv::Rect2f face = boxAround(centre, scaled.width / scaleX, scaled.height / scaleY);
    if (std::min(face.width, face.height) >= static_cast<float>(config.minFacePx)) {
      faces.push_back(face);
    }
  }
}

void FaceTracker::Impl::fit(const dlib::cv_image<dlib::bgr_pixel>& image, const cv::Rect2f& at,
                            FaceObservation& obs) {
  const dlib::rectangle rect = toDlib(at);
  const dlib::full_object_detection shape = predictor(image, rect);
  for (int i = 0; i < kNumLandmarks; ++i) {
    const dlib::point p = shape.part(static_cast<unsigned long>(i));
    landmarks[i] = toVector2d({static_cast<float>(p.x()), static_cast<float>(p.y())});
  }
  box = fromDlib(rect);
  tracking = true;
  seen = true;
  lastSeenBox = box;
  framesSinceSeen = 0;
  obs.status = TrackStatus::kOk;
  obs.landmarksPx = landmarks;
  obs.faceBoxPx = box;
}

bool FaceTracker::Impl::plausible(const cv::Rect2f& carried, cv::Size image) const {
  const float side = sideOf(carried);
  const float previousSide = sideOf(box);
  if (!std::isfinite(side) || side < static_cast<float>(config.minFacePx)) return false;
  for (const float ratio : {side / previousSide, side / detectedSide}) {
    if (ratio > kMaxSideRatio || ratio < 1.0f / kMaxSideRatio) return false;
  }
  const cv::Point2f shift = centreOf(carried) - centreOf(box);
  if (std::hypot(shift.x, shift.y) > kMaxCentreShift * previousSide) return false;
  return insideFraction(carried, image) >= kMinInsideFraction;
}

int FaceTracker::Impl::nearestFace(const cv::Rect2f& to, float maxDistance) const {
  const cv::Point2f centre = centreOf(to);
  const float side = sideOf(to);
  int best = -1;
  float bestDistance = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < faces.size(); ++i) {
    const cv::Point2f d = centreOf(faces[i]) - centre;
    const float distance = std::hypot(d.x, d.y) / side;
    if (distance <= maxDistance && distance < bestDistance) {
      best = static_cast<int>(i);
      bestDistance = distance;
    }
  }
  return best;
}

int FaceTracker::Impl::largestFace() const {
  const auto it = std::max_element(
      faces.begin(), faces.end(), [](const auto& a, const auto& b) { return a.area() < b.area(); });
  return static_cast<int>(it - faces.begin());
}

core::Result<std::unique_ptr<FaceTracker>> FaceTracker::create(const core::TrackerConfig& config) {
  assert(config.redetectInterval >= 1 && config.minFacePx >= 1 && config.detectMaxSidePx >= 64 &&
         "TrackerConfig out of the ranges loadConfig() enforces");
  const std::string& path = config.landmarkModel;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return core::fail(path + ": landmark model not found (install Debian package libdlib-data)");
  }
  const std::string cannotRead = path + ": cannot read landmark model: ";
  if (std::filesystem::is_directory(path, ec)) return core::fail(cannotRead + "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail(cannotRead + "cannot open the file");

  dlib::shape_predictor predictor;
  try {
    dlib::deserialize(predictor, in);
  } catch (const dlib::serialization_error& e) {
    // dlib's message is a chain of "while deserializing ..." lines; the first says what
    // failed. Running out of bytes is the common case (an interrupted download).
    in.clear();
    if (in.rdbuf()->sgetc() == std::char_traits<char>::eof()) {
      return core::fail(cannotRead + "file is truncated (ends after " +
                        std::to_string(std::filesystem::file_size(path, ec)) + " bytes)");
    }
    const std::string first = e.info.substr(0, e.info.find('\n'));
    return core::fail(cannotRead + "not a dlib shape predictor (" + oneLine(first) + ")");
  } catch (const std::exception& e) {  // e.g. bad_alloc from a corrupt size field
    return core::fail(cannotRead + oneLine(e.what()));
  }
  if (predictor.num_parts() != kNumLandmarks) {
    return core::fail(cannotRead + "expected a 68-point shape predictor, the model has " +
                      std::to_string(predictor.num_parts()) + " points");
  }
  auto impl = std::make_unique<Impl>(config, std::move(predictor));
  return std::unique_ptr<FaceTracker>(new FaceTracker(std::move(impl)));
}

FaceTracker::FaceTracker(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::unique_ptr<FaceTracker> FaceTracker::clone() const {
  dlib::shape_predictor predictor = impl_->predictor;
  return std::unique_ptr<FaceTracker>(
      new FaceTracker(std::make_unique<Impl>(impl_->config, std::move(predictor))));
}
FaceTracker::~FaceTracker() = default;

FaceObservation FaceTracker::track(const cv::Mat& bgr, int64_t seq, int64_t timestampUs) {
  return impl_->track(bgr, seq, timestampUs);
}

void FaceTracker::reset() { impl_->reset(); }

void FaceTracker::follow(const Shape68& landmarksPx) {
  Impl& m = *impl_;
  if (m.detectedSide <= 0) return;
  m.landmarks = landmarksPx;
  m.box = applyRelation(m.relation, landmarksPx);
  m.tracking = true;
  m.seen = true;
  m.lastSeenBox = m.box;
  m.framesSinceSeen = 0;
}

FaceTracker::Nearby FaceTracker::detectNear(const cv::Mat& bgr, const Shape68& landmarksPx) {
  Impl& m = *impl_;
  Nearby out;
  if (m.detectedSide <= 0) return out;
  const cv::Rect2f around = applyRelation(m.relation, landmarksPx);
  out.faces = m.detectAround(bgr, around);
  out.match = m.nearestFace(around, kMaxMatchDistance) >= 0;
  return out;
}

bool FaceTracker::isTracking() const { return impl_->tracking; }

}  // namespace mimic::analysis
