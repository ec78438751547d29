// The calibration report: what `mimic calibrate --report <dir>` writes (issue 3, item 9).
//
// Pictures a person would rather look at than read, plus the numbers behind them:
//   calibration.json       describePersonModel() + the calibration stats + per direction: disk
//                          angle, representative frame, frames nearest to it, and the landmark
//                          features (in inter-ocular units) its suggested label came from
//   projection_error.png   Figure 3.12: mean and 98th-percentile projection error per dimension
//   corpus_disk.png        every corpus frame projected on the 2D manifold disk (thesis 3.2.2.3,
//                          the "unfolded" manifold of 3.2.3.2), coloured by its nearest
//                          dominant direction; direction rays and labels at the rim, the neutral
//                          at the centre, a legend
//   disk_faces.png         Figure 3.13: the unfolded disk with the face synthesised at each
//                          dominant direction and at the neutral, and an inner ring of faces
//                          given by the TPS control map (4.3.2) between the directions
//   aam_modes.png          Figure 3.2: the first appearance modes at -2 std, mean, +2 std
//   corpus_projection.csv  one line per corpus frame: source frame, disk angle and radius,
//                          nearest direction and its label, projection error
//   acd_curve.png          Figure 4.3: the map A's ACD curve onto the default head, with the
//                          chosen regressors (retarget_report.h; calibration.json "retargeting"
//                          has the numbers and A's held-out error)
// Each drawing function is pure and re-entrant and returns the picture together with where it
// put things, so tests (and users) can find a frame or a face in it. Every file is written to
// "<dir>/.<name>.partial" and renamed into place, so a reader never sees half a file.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "analysis/person_model/calibration.h"
#include "analysis/person_model/person_model.h"
#include "core/error.h"

namespace mimic::app {

// The facts `mimic inspect --json` prints about a person model.
nlohmann::json describePersonModel(const analysis::PersonModel& model);

// Figure 3.12-style plot: mean (blue) and 98th-percentile (red) projection error against the
// manifold dimension, unavailable dimensions left out.
cv::Mat projectionErrorPlot(const std::vector<analysis::DimensionalityRow>& rows);

// Where one corpus frame lands on the 2D disk.
struct CorpusProjection {
  int corpusIndex = 0;
  int64_t frame = -1;         // source video frame (PersonModel::corpusSeq)
  float x = 0, y = 0;         // disk coordinates (unit disk, y up as in the thesis figures)
  float angleDeg = 0;         // atan2(y, x) in [0, 360); 0 at the neutral
  float radius = 0;           // intensity in [0, 1]
  int nearestDirection = -1;  // -1 exactly at the neutral
  float error = 0;            // distance to the manifold in appearance space
};

// Projects every corpus column on the model's 2D manifold (PersonModel::manifold).
std::vector<CorpusProjection> projectCorpus(const analysis::PersonModel& model);

// Colour (BGR) of dominant direction k in the report pictures; kNeutralColour for frames at
// the neutral. Distinct for k < 10, then cycling through hues.
cv::Scalar directionColour(int k);
inline const cv::Scalar kNeutralColour(128, 128, 128);

// Label of direction k with its index, e.g. "d2 joy"; "d2" when the model has no label.
std::string directionCaption(const analysis::PersonModel& model, int k);

// Disk geometry shared by the disk pictures: disk point (x, y) -> pixel
// (centre.x + radius * x, centre.y - radius * y).
struct DiskFrame {
  cv::Point2f centrePx;
  float radiusPx = 0;
  cv::Point2f toPixel(float x, float y) const {
    return {centrePx.x + radiusPx * x, centrePx.y - radiusPx * y};
  }
};

struct CorpusDiskPicture {
  cv::Mat image;  // CV_8UC3
  DiskFrame disk;
  int pointRadiusPx = 0;  // each corpus frame is a filled disc of this radius
  int neutralMarkPx = 0;  // the neutral mark covers this radius around the centre
};

// corpus_disk.png. Frames are drawn in corpus order (later frames over earlier ones), each a
// filled disc in directionColour(nearestDirection); the neutral mark is drawn on top.
CorpusDiskPicture drawCorpusDisk(const analysis::PersonModel& model,
                                 const std::vector<CorpusProjection>& projections);

// One synthesised face placed in a picture.
struct PlacedFace {
  cv::Rect rectPx;             // where renderFace(appearance, rectPx.size()) was copied (grey
                               // replicated to B, G, R)
  Eigen::VectorXf appearance;  // c
  std::string caption;
};

struct DiskFacesPicture {
  cv::Mat image;  // CV_8UC3
  DiskFrame disk;
  PlacedFace neutral;                  // at the centre
  std::vector<PlacedFace> directions;  // one per dominant direction, at its rim position
  std::vector<PlacedFace> ring;  // TPS control map at `ringRadius`, halfway between directions
  float ringRadius = 0;
};

// disk_faces.png (Figure 3.13). `thumbPx`: side of the direction and neutral faces (the ring's
// are 3/4 of it).
DiskFacesPicture drawDiskFaces(const analysis::PersonModel& model, int thumbPx = 112);

struct AamModesPicture {
  cv::Mat image;  // CV_8UC3
  // cells[m][j]: mode m (0-based), j = 0: -2 std, 1: mean, 2: +2 std.
  std::vector<std::vector<PlacedFace>> cells;
};

// aam_modes.png (Figure 3.2): rows are the first min(maxModes, N_a) appearance modes; the
// columns c = -2 sqrt(var_m) e_m, 0 (the mean face), +2 sqrt(var_m) e_m.
AamModesPicture drawAamModes(const analysis::PersonModel& model, int maxModes = 4,
                             int cellPx = 128);

// corpus_projection.csv (header line, then one line per corpus frame).
std::string corpusProjectionCsv(const analysis::PersonModel& model,
                                const std::vector<CorpusProjection>& projections);

// Writes `bytes` atomically through core::writeFileAtomic ("<path>.partial", renamed). Errors:
//   "<path>: cannot write (<reason>)", "<path>: cannot move into place (<reason>)".
core::Result<void> writeFileAtomically(const std::string& path, const std::string& bytes);
// PNG-encodes `image` and writes it atomically. Extra error: "<path>: cannot encode PNG".
core::Result<void> writePngAtomically(const std::string& path, const cv::Mat& image);

// Creates `dir` if needed and writes every file listed at the top. Stops at the first failure,
// whose message names the file (or "<dir>: cannot create directory (<reason>)").
core::Result<void> writeCalibrationReport(const analysis::PersonModel& model,
                                          const analysis::CalibrationStats& stats,
                                          const std::string& dir);

}  // namespace mimic::app
