// A generic 3D 68-point face: the prior of the 3D shape model's depth (nonrigid_sfm.h) and the
// shape behind the generic head-pose estimate (estimateHeadPose).
//
// The values are the project's default avatar's landmark vertices (a stylised head, so the
// proportions are plausible rather than measured; a person's model refines them from video).
#pragma once

#include <Eigen/Core>

#include "analysis/aam/shape_alignment.h"
#include "analysis/fitting/head_pose.h"

namespace mimic::analysis {

// 204 interleaved values (x0, y0, z0, ...) in the image frame of head_pose.h (x right, y down,
// z away from the camera), metres, the face looking at the camera.
Eigen::VectorXf genericFaceTemplate3d();

// Head pose of a 68-point face without a person model: the generic template fitted to the
// points by a rigid weak-perspective pose (ShapeModel3D::fit with no modes). Angles in the
// renderer convention of head_pose.h; absolute angles carry the template's bias (a person's
// face is not the template), so thresholds should be relative to the person's usual pose.
// Thread-safe.
HeadPose estimateHeadPose(const Landmarks& landmarksPx);

}  // namespace mimic::analysis
