#include "app/calibration_report.h"
#include "app/retarget_report.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "analysis/aam/aam_model.h"
#include "analysis/manifold/control_map.h"
#include "analysis/manifold/expression_labels.h"
#include "analysis/manifold/expression_manifold.h"
#include "core/atomic_file.h"

namespace mimic::app {
namespace {

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kLightGrey(225, 225, 225);
const cv::Scalar kMidGrey(170, 170, 170);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void putTextAt(cv::Mat& img, const std::string& text, cv::Point origin, double scale = 0.45,
               const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(img, text, origin, kFont, scale, colour, thickness, cv::LINE_AA);
}

// Draws `text` so that its box touches `anchor` from the side facing away from the disk
// centre, given the outward unit vector (ux, uy) in pixels.
void putTextOutward(cv::Mat& img, const std::string& text, cv::Point2f anchor, float ux, float uy,
                    double scale = 0.45) {
  int baseline = 0;
  const cv::Size box = cv::getTextSize(text, kFont, scale, 1, &baseline);
  // Move the box centre outwards until the box's border, not its centre, is at the anchor.
  const float hw = box.width / 2.f + 2.f, hh = box.height / 2.f + 2.f;
  const float d = std::min(std::abs(ux) > 1e-3f ? hw / std::abs(ux) : 1e9f,
                           std::abs(uy) > 1e-3f ? hh / std::abs(uy) : 1e9f);
  const float cx = anchor.x + ux * d, cy = anchor.y + uy * d;
  putTextAt(img, text, cv::Point(cvRound(cx - box.width / 2.f), cvRound(cy + box.height / 2.f)),
            scale);
}

// Draws `text` beside `rect` on the side the outward unit vector (ux, uy) (pixels, y down)
// points to most: left or right of it, vertically centred, or above or below it, centred.
void putTextBeside(cv::Mat& img, const std::string& text, const cv::Rect& rect, float ux, float uy,
                   double scale = 0.5) {
  int baseline = 0;
  const cv::Size box = cv::getTextSize(text, kFont, scale, 1, &baseline);
  constexpr int kGap = 8;
  cv::Point origin;  // putText's origin: bottom-left of the text
  if (std::abs(ux) >= std::abs(uy)) {
    origin.x = ux > 0 ? rect.br().x + kGap : rect.x - kGap - box.width;
    origin.y = rect.y + rect.height / 2 + box.height / 2;
  } else {
    origin.x = rect.x + rect.width / 2 - box.width / 2;
    origin.y = uy > 0 ? rect.br().y + kGap + box.height : rect.y - kGap;
  }
  putTextAt(img, text, origin, scale);
}

double angleDegrees(double x, double y) {
  double a = std::atan2(y, x) * 180.0 / std::numbers::pi;
  if (a < 0) a += 360.0;
  return a;
}

// renderFace(c, size) as BGR, copied into `canvas` at `rect` (which must lie inside it).
PlacedFace placeFace(cv::Mat& canvas, const analysis::AamModel& aam, const Eigen::VectorXf& c,
                     cv::Rect rect, std::string caption) {
  cv::Mat grey = aam.renderFace(c, rect.size()), bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  bgr.copyTo(canvas(rect));
  return PlacedFace{rect, c, std::move(caption)};
}

cv::Rect centredRect(cv::Point2f centre, int side) {
  return cv::Rect(cvRound(centre.x - side / 2.f), cvRound(centre.y - side / 2.f), side, side);
}

bool hasDisk(const analysis::PersonModel& m) {
  return m.manifold.dimension == 2 && m.manifold.simplices.cols() >= 1 &&
         m.manifold.embedding.rows() == 2 &&
         m.manifold.embedding.cols() == m.manifold.directions.cols() &&
         m.manifold.neutral.size() == m.corpus.rows();
}

}  // namespace

nlohmann::json describePersonModel(const analysis::PersonModel& m) {
  nlohmann::json j;
  j["source_video"] = m.sourceVideo;
  if (m.motionDynamics.empty()) {
    j["motion_dynamics"] = "none stored: the avatar uses the shipped defaults";
  } else {
    const nlohmann::json d =
        nlohmann::json::parse(m.motionDynamics, nullptr, /*allow_exceptions=*/false);
    if (d.is_discarded() || !d.is_object()) {
      j["motion_dynamics"] = "stored but not valid JSON";
    } else {
      nlohmann::json s = {{"axes", d.contains("axes") ? d["axes"].size() : 0}};
      if (d.contains("training") && d["training"].contains("person_adaptation"))
        s["person_adaptation"] = d["training"]["person_adaptation"];
      j["motion_dynamics"] = s;
    }
  }
  j["frames_read"] = m.framesRead;
  j["corpus_size"] = m.corpus.cols();
  j["appearance_modes"] = m.aam.appearance.numModes();
  j["appearance_variance_kept"] = m.aam.appearance.keptFraction();
  j["shape_modes"] = m.aam.shape.numModes();
  j["texture_modes"] = m.aam.texture.numModes();
  j["neutral_frame"] = m.directions.neutralIndex >= 0 &&
                               m.directions.neutralIndex < static_cast<int>(m.corpusSeq.size())
                           ? m.corpusSeq[m.directions.neutralIndex]
                           : -1;
  j["dominant_directions"] = m.directions.numDirections();
  j["manifold_dimension"] = m.manifold.dimension;
  nlohmann::json table = nlohmann::json::array();
  for (const analysis::DimensionalityRow& r : m.dimensionality) {
    nlohmann::json row{{"dimension", r.dimension}, {"available", r.available}};
    if (r.available) {
      row["simplices"] = r.numSimplices;
      row["mean_error"] = r.meanError;
      row["p98_error"] = r.p98Error;
    } else {
      row["reason"] = r.reason;
    }
    table.push_back(row);
  }
  j["projection_error"] = table;
  nlohmann::json reduced = nlohmann::json::array();
  for (size_t i = 0; i < m.reducedDatabase.frames.size(); ++i) {
    const int f = m.reducedDatabase.frames[i];
    nlohmann::json e{{"corpus_index", f}};
    if (f >= 0 && f < static_cast<int>(m.corpusSeq.size())) e["frame"] = m.corpusSeq[f];
    if (i < m.reducedDatabase.steps.size()) {
      e["mean_error"] = m.reducedDatabase.steps[i].meanError;
      e["max_error"] = m.reducedDatabase.steps[i].maxError;
    }
    reduced.push_back(e);
  }
  j["reduced_database"] = reduced;
  j["labels"] = m.labels;
  j["pose_component_removed"] = m.poseToAppearance.size() != 0;
  return j;
}

cv::Mat projectionErrorPlot(const std::vector<analysis::DimensionalityRow>& rows) {
  const cv::Size size(480, 320);
  const int left = 60, right = 20, top = 20, bottom = 40;
  cv::Mat img(size, CV_8UC3, kWhite);
  double maxError = 0;
  int maxDim = 1;
  for (const auto& r : rows) {
    maxDim = std::max(maxDim, r.dimension);
    if (r.available) maxError = std::max(maxError, r.p98Error);
  }
  if (maxError <= 0) maxError = 1;
  auto at = [&](int dim, double e) {
    const double x = left + (dim - 1) * double(size.width - left - right) / std::max(1, maxDim - 1);
    const double y = size.height - bottom - e / maxError * (size.height - top - bottom);
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  cv::line(img, at(1, 0), at(maxDim, 0), kBlack);
  cv::line(img, at(1, 0), at(1, maxError), kBlack);
  for (int d = 1; d <= maxDim; ++d)
    cv::putText(img, std::to_string(d), at(d, 0) + cv::Point(-4, 18), kFont, 0.4, kBlack);
  char label[32];
  std::snprintf(label, sizeof(label), "%.3g", maxError);
  cv::putText(img, label, at(1, maxError) + cv::Point(-55, 5), kFont, 0.4, kBlack);
  cv::putText(img, "manifold dimension", cv::Point(size.width / 2 - 60, size.height - 5), kFont,
              0.4, kBlack);
  for (int series = 0; series < 2; ++series) {
    const cv::Scalar colour = series == 0 ? cv::Scalar(200, 0, 0) : cv::Scalar(0, 0, 200);
    std::optional<cv::Point> prev;
    for (const auto& r : rows) {
      if (!r.available) continue;
      const cv::Point p = at(r.dimension, series == 0 ? r.meanError : r.p98Error);
      if (prev) cv::line(img, *prev, p, colour, 2, cv::LINE_AA);
      cv::circle(img, p, 3, colour, cv::FILLED, cv::LINE_AA);
      prev = p;
    }
  }
  return img;
}

std::vector<CorpusProjection> projectCorpus(const analysis::PersonModel& m) {
  std::vector<CorpusProjection> out;
  if (!hasDisk(m)) return out;
  const analysis::ExpressionManifold manifold(m.manifold);
  out.reserve(static_cast<size_t>(m.corpus.cols()));
  for (Eigen::Index i = 0; i < m.corpus.cols(); ++i) {
    const analysis::ManifoldProjection p = manifold.project(m.corpus.col(i));
    CorpusProjection c;
    c.corpusIndex = static_cast<int>(i);
    c.frame = i < static_cast<Eigen::Index>(m.corpusSeq.size()) ? m.corpusSeq[i] : -1;
    c.x = p.point(0);
    c.y = p.point(1);
    c.radius = p.radius;
    c.angleDeg = p.radius > 0 ? static_cast<float>(angleDegrees(c.x, c.y)) : 0.f;
    c.nearestDirection = p.nearestDirection;
    c.error = p.error;
    out.push_back(c);
  }
  return out;
}

cv::Scalar directionColour(int k) {
  // Tableau 10 without its grey (kept for the neutral), plus a teal; BGR.
  static const cv::Scalar kPalette[] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},  {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {34, 189, 188}, {207, 190, 23}, {128, 128, 0}};
  constexpr int kN = static_cast<int>(std::size(kPalette));
  if (k < 0) return kNeutralColour;
  if (k < kN) return kPalette[k];
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((k * 47) % 180, 200, 210)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b v = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(v[0], v[1], v[2]);
}

std::string directionCaption(const analysis::PersonModel& m, int k) {
  // Appended piecewise: "literal" + std::string&& trips GCC 12's -Wrestrict (a false positive).
  std::string s = "d";
  s += std::to_string(k);
  if (k >= 0 && k < static_cast<int>(m.labels.size()) && !m.labels[k].empty()) {
    s += ' ';
    s += m.labels[k];
  }
  return s;
}

CorpusDiskPicture drawCorpusDisk(const analysis::PersonModel& m,
                                 const std::vector<CorpusProjection>& projections) {
  CorpusDiskPicture pic;
  const int nd = hasDisk(m) ? static_cast<int>(m.manifold.directions.cols()) : 0;
  const int legendWidth = 250;
  const float radius = 240.f, margin = 90.f;
  const int side = static_cast<int>(2 * (radius + margin));
  pic.image = cv::Mat(side + 20, side + legendWidth, CV_8UC3, kWhite);
  pic.disk = DiskFrame{cv::Point2f(radius + margin, radius + margin + 20), radius};
  pic.pointRadiusPx = 3;
  pic.neutralMarkPx = 9;
  cv::Mat& img = pic.image;
  const cv::Point centre(cvRound(pic.disk.centrePx.x), cvRound(pic.disk.centrePx.y));

  putTextAt(img,
            "corpus on the expression disk (" + std::to_string(projections.size()) +
                " frames; radius = intensity)",
            cv::Point(10, 20), 0.5);
  cv::circle(img, centre, cvRound(radius), cv::Scalar(246, 246, 246), cv::FILLED, cv::LINE_AA);
  cv::circle(img, centre, cvRound(radius / 2), kLightGrey, 1, cv::LINE_AA);
  cv::circle(img, centre, cvRound(radius), kMidGrey, 1, cv::LINE_AA);
  for (int k = 0; k < nd; ++k) {
    const float t = analysis::diskAngle(m.manifold, k);
    const cv::Point2f rim = pic.disk.toPixel(std::cos(t), std::sin(t));
    cv::line(img, centre, rim, directionColour(k), 1, cv::LINE_AA);
  }
  // LINE_8 discs: the pixel at a frame's position is exactly its direction's colour.
  std::vector<int> counts(static_cast<size_t>(nd) + 1, 0);
  for (const CorpusProjection& p : projections) {
    const cv::Point2f px = pic.disk.toPixel(p.x, p.y);
    cv::circle(img, cv::Point(cvRound(px.x), cvRound(px.y)), pic.pointRadiusPx,
               directionColour(p.nearestDirection), cv::FILLED, cv::LINE_8);
    if (p.nearestDirection >= 0 && p.nearestDirection < nd)
      ++counts[p.nearestDirection];
    else
      ++counts[nd];
  }
  for (int k = 0; k < nd; ++k) {
    const float t = analysis::diskAngle(m.manifold, k);
    const float ux = std::cos(t), uy = -std::sin(t);  // outward, in pixels (y down)
    const cv::Point2f rim = pic.disk.toPixel(std::cos(t), std::sin(t));
    cv::circle(img, rim, 7, directionColour(k), cv::FILLED, cv::LINE_AA);
    cv::circle(img, rim, 7, kBlack, 1, cv::LINE_AA);
    putTextOutward(img, directionCaption(m, k), rim + cv::Point2f(ux * 9.f, uy * 9.f), ux, uy, 0.5);
  }
  cv::circle(img, centre, pic.neutralMarkPx - 2, kWhite, cv::FILLED, cv::LINE_AA);
  cv::circle(img, centre, pic.neutralMarkPx - 2, kBlack, 2, cv::LINE_AA);

  // Legend.
  const int lx = side + 10;
  int ly = 60;
  putTextAt(img, "nearest direction", cv::Point(lx, ly), 0.5);
  ly += 24;
  for (int k = 0; k <= nd; ++k) {
    const cv::Scalar colour = k < nd ? directionColour(k) : kNeutralColour;
    cv::rectangle(img, cv::Rect(lx, ly - 11, 14, 14), colour, cv::FILLED);
    const std::string text = (k < nd ? directionCaption(m, k) : std::string("at the neutral")) +
                             " (" + std::to_string(counts[k]) + ")";
    putTextAt(img, text, cv::Point(lx + 22, ly));
    ly += 22;
  }
  ly += 10;
  cv::circle(img, cv::Point(lx + 7, ly - 4), 6, kBlack, 2, cv::LINE_AA);
  putTextAt(img, "neutral frame", cv::Point(lx + 22, ly));
  ly += 22;
  cv::line(img, cv::Point(lx, ly - 4), cv::Point(lx + 14, ly - 4), kMidGrey, 1, cv::LINE_AA);
  putTextAt(img, "half intensity", cv::Point(lx + 22, ly));
  if (!m.dimensionality.empty() && m.dimensionality.size() >= 2 && m.dimensionality[1].available) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "2D projection error: mean %.3g", m.dimensionality[1].meanError);
    putTextAt(img, buf, cv::Point(lx, ly + 34), 0.4);
  }
  return pic;
}

DiskFacesPicture drawDiskFaces(const analysis::PersonModel& m, int thumbPx) {
  DiskFacesPicture pic;
  const analysis::AamModel aam(m.aam);
  const int nd = hasDisk(m) ? static_cast<int>(m.manifold.directions.cols()) : 0;
  const int ringPx = thumbPx * 3 / 4;
  const float t = static_cast<float>(thumbPx);
  // Ring faces halfway out must clear the centre face and the rim faces (1.24 thumbs apart
  // along a diagonal), and neighbouring ring faces each other (1.06 thumbs along a diagonal).
  const float sinHalf = nd >= 2 ? std::sin(std::numbers::pi_v<float> / nd) : 1.f;
  const float radius = std::max(2.6f * t, 1.1f * t / sinHalf);
  pic.ringRadius = 0.5f;
  const float margin = 0.5f * t + 140.f;  // room for a caption beside a rim face
  const int side = static_cast<int>(std::ceil(2 * (radius + margin)));
  pic.image = cv::Mat(side, side, CV_8UC3, kWhite);
  pic.disk = DiskFrame{cv::Point2f(side / 2.f, side / 2.f), radius};
  cv::Mat& img = pic.image;
  const cv::Point centre(cvRound(pic.disk.centrePx.x), cvRound(pic.disk.centrePx.y));

  cv::circle(img, centre, cvRound(radius), cv::Scalar(246, 246, 246), cv::FILLED, cv::LINE_AA);
  cv::circle(img, centre, cvRound(radius), kMidGrey, 1, cv::LINE_AA);
  cv::circle(img, centre, cvRound(radius * pic.ringRadius), kLightGrey, 1, cv::LINE_AA);
  for (int k = 0; k < nd; ++k) {
    const float a = analysis::diskAngle(m.manifold, k);
    cv::line(img, centre, pic.disk.toPixel(std::cos(a), std::sin(a)), directionColour(k), 1,
             cv::LINE_AA);
  }
  putTextAt(img, "expression disk: faces at the dominant directions (rim), the neutral (centre)",
            cv::Point(10, 20), 0.45);
  putTextAt(img, "inner ring: TPS control map at radius 0.5, halfway between directions",
            cv::Point(10, 40), 0.45);
  if (nd == 0) return pic;

  // Inner ring through the control map (thesis 4.3.2): what the avatar would be driven to.
  const analysis::ThinPlateSpline controlMap(m.controlMap);
  const bool mapUsable = controlMap.inputDim() == 2 && controlMap.outputDim() == m.corpus.rows();
  const std::vector<int>& order = m.manifold.cyclicOrder;
  if (mapUsable && static_cast<int>(order.size()) == nd) {
    for (int k = 0; k < nd; ++k) {
      const int a = order[k], b = order[(k + 1) % nd];
      const float ta = analysis::diskAngle(m.manifold, a);
      float tb = analysis::diskAngle(m.manifold, b);
      if (tb <= ta) tb += 2.f * std::numbers::pi_v<float>;
      const float mid = 0.5f * (ta + tb);
      // Dynamic-size, as evaluate() takes (a fixed Vector2f trips GCC 12's -Warray-bounds).
      Eigen::VectorXf p(2);
      p << pic.ringRadius * std::cos(mid), pic.ringRadius * std::sin(mid);
      const cv::Rect rect = centredRect(pic.disk.toPixel(p(0), p(1)), ringPx);
      pic.ring.push_back(placeFace(img, aam, controlMap.evaluate(p), rect,
                                   directionCaption(m, a) + " / " + directionCaption(m, b)));
    }
  }
  for (int k = 0; k < nd; ++k) {
    const float a = analysis::diskAngle(m.manifold, k);
    const cv::Point2f at = pic.disk.toPixel(std::cos(a), std::sin(a));
    const cv::Rect rect = centredRect(at, thumbPx);
    cv::rectangle(img, rect - cv::Point(3, 3) + cv::Size(6, 6), directionColour(k), cv::FILLED);
    const Eigen::VectorXf c = m.manifold.neutral + m.manifold.directions.col(k);
    pic.directions.push_back(placeFace(img, aam, c, rect, directionCaption(m, k)));
    putTextBeside(img, pic.directions.back().caption, rect, std::cos(a), -std::sin(a));
  }
  pic.neutral =
      placeFace(img, aam, m.manifold.neutral, centredRect(pic.disk.centrePx, thumbPx), "neutral");
  putTextAt(img, "neutral", cv::Point(pic.neutral.rectPx.x, pic.neutral.rectPx.br().y + 16), 0.5);
  return pic;
}

AamModesPicture drawAamModes(const analysis::PersonModel& m, int maxModes, int cellPx) {
  AamModesPicture pic;
  const analysis::AamModel aam(m.aam);
  const analysis::Pca& pca = m.aam.appearance;
  const int rows = std::min(maxModes, pca.numModes());
  const int left = 120, top = 50, gap = 8;
  pic.image = cv::Mat(top + std::max(rows, 1) * (cellPx + gap) + 10, left + 3 * (cellPx + gap) + 10,
                      CV_8UC3, kWhite);
  cv::Mat& img = pic.image;
  putTextAt(img, "appearance modes (thesis Fig. 3.2)", cv::Point(10, 18), 0.5);
  const char* headers[] = {"-2 std", "mean", "+2 std"};
  for (int j = 0; j < 3; ++j)
    putTextAt(img, headers[j], cv::Point(left + j * (cellPx + gap) + cellPx / 2 - 22, top - 8),
              0.5);
  const Eigen::VectorXf mean = Eigen::VectorXf::Zero(pca.numModes());
  for (int r = 0; r < rows; ++r) {
    const float sd = std::sqrt(std::max(0.f, pca.variances(r)));
    std::vector<PlacedFace> row;
    for (int j = 0; j < 3; ++j) {
      Eigen::VectorXf c = mean;
      c(r) = static_cast<float>(j - 1) * 2.f * sd;
      const cv::Rect rect(left + j * (cellPx + gap), top + r * (cellPx + gap), cellPx, cellPx);
      row.push_back(
          placeFace(img, aam, c, rect, "mode " + std::to_string(r + 1) + " " + headers[j]));
    }
    pic.cells.push_back(std::move(row));
    char buf[48];
    const float share = pca.totalVariance > 0 ? 100.f * pca.variances(r) / pca.totalVariance : 0.f;
    const int y = top + r * (cellPx + gap) + cellPx / 2;
    putTextAt(img, "mode " + std::to_string(r + 1), cv::Point(10, y - 4), 0.5);
    std::snprintf(buf, sizeof buf, "%.1f%% var.", share);
    putTextAt(img, buf, cv::Point(10, y + 16), 0.45);
  }
  return pic;
}

std::string corpusProjectionCsv(const analysis::PersonModel& m,
                                const std::vector<CorpusProjection>& projections) {
  std::string out = "frame,corpus_index,angle_deg,radius,nearest_direction,label,error\n";
  char buf[160];
  for (const CorpusProjection& p : projections) {
    const std::string label = p.nearestDirection < 0 ? "neutral"
                              : p.nearestDirection < static_cast<int>(m.labels.size())
                                  ? m.labels[p.nearestDirection]
                                  : "";
    std::snprintf(buf, sizeof buf, "%lld,%d,%.2f,%.4f,%d,%s,%.5g\n",
                  static_cast<long long>(p.frame), p.corpusIndex, p.angleDeg, p.radius,
                  p.nearestDirection, label.c_str(), p.error);
    out += buf;
  }
  return out;
}

core::Result<void> writeFileAtomically(const std::string& path, const std::string& bytes) {
  return core::writeFileAtomic(path, bytes);
}

core::Result<void> writePngAtomically(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> png;
  if (image.empty() || !cv::imencode(".png", image, png))
    return core::fail(path + ": cannot encode PNG");
  return writeFileAtomically(path, std::string(png.begin(), png.end()));
}

core::Result<void> writeCalibrationReport(const analysis::PersonModel& m,
                                          const analysis::CalibrationStats& stats,
                                          const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return core::fail(dir + ": cannot create directory (" + ec.message() + ")");
  if (!hasDisk(m))
    return core::fail(dir + ": the report needs a 2D manifold, the model's has dimension " +
                      std::to_string(m.manifold.dimension));

  const std::vector<CorpusProjection> projections = projectCorpus(m);
  nlohmann::json j = describePersonModel(m);
  j["stats"] = {{"frames_tracked", stats.framesTracked},
                {"frames_too_small", stats.framesSmall},
                {"frames_turned", stats.framesTurned},
                {"track_seconds", stats.trackSeconds},
                {"model_seconds", stats.modelSeconds}};
  // Per direction: where it sits on the disk, how much of the corpus is nearest to it, and
  // the landmark measurements its suggested label was read from (expression_labels.h).
  const std::vector<analysis::ExpressionLabel> suggested =
      analysis::labelDirections(analysis::AamModel(m.aam), m.directions);
  nlohmann::json dirs = nlohmann::json::array();
  for (int k = 0; k < static_cast<int>(m.manifold.directions.cols()); ++k) {
    int count = 0;
    double radiusSum = 0;
    for (const CorpusProjection& p : projections)
      if (p.nearestDirection == k) ++count, radiusSum += p.radius;
    const int rep = k < static_cast<int>(m.directions.representative.size())
                        ? m.directions.representative[k]
                        : -1;
    dirs.push_back(
        {{"index", k},
         {"label", k < static_cast<int>(m.labels.size()) ? m.labels[k] : ""},
         {"disk_angle_deg", angleDegrees(m.manifold.embedding(0, k), m.manifold.embedding(1, k))},
         {"representative_frame",
          rep >= 0 && rep < static_cast<int>(m.corpusSeq.size()) ? m.corpusSeq[rep] : -1},
         {"nearest_frames", count},
         {"mean_radius", count ? radiusSum / count : 0.0}});
    if (k < static_cast<int>(suggested.size())) {
      const analysis::ExpressionFeatures& f = suggested[k].features;
      dirs.back()["features_iod"] = {
          {"corner_lift", f.cornerLift}, {"mouth_open", f.mouthOpen},
          {"mouth_width", f.mouthWidth}, {"upper_lip_raise", f.upperLipRaise},
          {"brow_raise", f.browRaise},   {"inner_brow_raise", f.innerBrowRaise},
          {"brow_gap", f.browGap},       {"eye_open", f.eyeOpen}};
    }
  }
  j["directions"] = dirs;
  j["report_files"] = {"calibration.json", "projection_error.png", "corpus_disk.png",
                       "disk_faces.png",   "aam_modes.png",        "corpus_projection.csv"};
  // Retargeting onto the default head (retarget_report.h); a model that cannot be retargeted
  // says why instead.
  auto retarget = defaultHeadRetargetMap(m);
  if (retarget) {
    j["retargeting"] = describeRetargetMap(*retarget);
    j["report_files"].push_back("acd_curve.png");
  } else {
    j["retargeting"] = {{"error", retarget.error().message}};
  }

  const std::string base = (std::filesystem::path(dir) / "").string();
  if (auto r = writeFileAtomically(base + "calibration.json", j.dump(2) + "\n"); !r) return r;
  if (auto r =
          writePngAtomically(base + "projection_error.png", projectionErrorPlot(m.dimensionality));
      !r)
    return r;
  if (auto r = writePngAtomically(base + "corpus_disk.png", drawCorpusDisk(m, projections).image);
      !r)
    return r;
  if (auto r = writePngAtomically(base + "disk_faces.png", drawDiskFaces(m).image); !r) return r;
  if (auto r = writePngAtomically(base + "aam_modes.png", drawAamModes(m).image); !r) return r;
  if (retarget) {
    if (auto r = writePngAtomically(base + "acd_curve.png", acdCurvePlot(*retarget)); !r) return r;
  }
  return writeFileAtomically(base + "corpus_projection.csv", corpusProjectionCsv(m, projections));
}

}  // namespace mimic::app
