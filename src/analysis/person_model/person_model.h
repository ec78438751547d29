// A person model: everything calibration learns from one person's video (issue 3).
//
// Holds the AAM (thesis 3.1.1), the appearance corpus (one c per kept frame), the neutral and
// dominant directions (3.2.2.1), the 2D simplex fan (3.2.2), the projection-error study over
// manifold dimensions 1..8 (Figure 3.12), the reduced database (4.1.1), the TPS control map
// (4.3.2) and suggested labels. A plain struct; the file functions are re-entrant.
//
// File format (little-endian binary, version kPersonModelVersion):
//   8 bytes  magic "MIMICPM\0"
//   u32      format version
//   u64      payload size in bytes
//   u32      FNV-1a (32-bit) of the payload
//   payload  the fields in declaration order (matrices as i64 rows, i64 cols, column-major
//            f32/i32 data; strings as u64 length + bytes; vectors as u64 count + items)
// savePersonModel writes "<path>.partial" and renames it over <path>, so a crash never leaves
// a half-written model under the final name.
// Load errors (exact texts):
//   "<path>: no such file"
//   "<path>: not a person model (bad magic)"
//   "<path>: unsupported person model version <v> (expected <oldest> to <kPersonModelVersion>)"
//   "<path>: truncated (header says <n> payload bytes, file has <m>)"
//   "<path>: corrupt (checksum mismatch)"
//   "<path>: corrupt (<n> bytes after the payload)"
//   "<path>: corrupt (<what> out of range)"
// Version 2 files (no motion dynamics) still load, with motionDynamics empty; version 2 and 3
// files load without the 2.5D shape model (shape3d empty: the AAM fitter cannot track with
// them, `mimic calibrate` again to get one).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/aam/aam_model.h"
#include "analysis/fitting/shape_model_3d.h"
#include "analysis/manifold/control_map.h"
#include "analysis/manifold/dominant_directions.h"
#include "analysis/manifold/expression_manifold.h"
#include "analysis/manifold/reduced_database.h"
#include "core/error.h"

namespace mimic::analysis {

// 2: pose component, 3: motion dynamics, 4: 2.5D AAM (3D shape model, fit gate)
inline constexpr uint32_t kPersonModelVersion = 4;
inline constexpr uint32_t kOldestPersonModelVersion = 2;

struct PersonModel {
  std::string sourceVideo;
  int framesRead = 0;               // frames decoded from the video
  std::vector<int64_t> corpusSeq;   // source frame index of each corpus column
  AamModelData aam;
  Eigen::MatrixXf corpus;           // N_a x N appearance vectors
  DominantDirections directions;
  SimplexFanData manifold;          // dimension 2
  std::vector<DimensionalityRow> dimensionality;  // dims 1..8
  ReducedDatabase reducedDatabase;
  ThinPlateSplineData controlMap;
  std::vector<std::string> labels;  // one per dominant direction
  // Pose component (issue 3: no dominant direction may be a head turn): the corpus vectors are
  // c - poseToAppearance * (pose - poseMean), pose = (yaw, pitch) in degrees from
  // estimateHeadPose; readers apply the same correction to every projected face.
  // N_a x 2 (zero when not estimated) and 2.
  Eigen::MatrixXf poseToAppearance;
  Eigen::Vector2f poseMean = Eigen::Vector2f::Zero();
  // The person's motion dynamics (thesis ch. 5): a "mimic-dynamics" JSON document (see
  // avatar/motion/dynamics_params.h), the shipped defaults adapted to this person's amplitude
  // scales by `mimic calibrate` (avatar/learning/person_adaptation.h). Kept as text so that the
  // analysis module does not depend on the avatar module; empty = none (the defaults are used).
  std::string motionDynamics;
  // The 2.5D AAM (issue 10, thesis 6.2): the person's 3D shape model (fitting/nonrigid_sfm.h),
  // and the fitter's quality gate: a fit whose texture residual exceeds fitGate is not this
  // person's face (set from the corpus residuals at calibration). poseFree: the AAM's 2D shape
  // model was trained on the frontal projections of the fitted 3D shapes, so c carries no head
  // pose (appearance vectors come from the fitter, fitting/aam_fitter.h poseFreeAppearance).
  // Empty / false in version 2-3 files and in models calibrated with --tracker dlib.
  ShapeModel3DData shape3d;
  bool poseFree = false;
  float fitGate = 0;
  float fitResidualMedian = 0;
  bool hasShapeModel() const { return shape3d.mean.size() != 0; }
};

core::Result<void> savePersonModel(const PersonModel& model, const std::string& path);
core::Result<PersonModel> loadPersonModel(const std::string& path);

// FNV-1a 32-bit hash of `size` bytes.
uint32_t fnv1a32(const void* data, size_t size);

}  // namespace mimic::analysis
