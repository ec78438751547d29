// A generic 3D 68-point face: the prior of the 3D shape model's depth (nonrigid_sfm.h) and the
// shape behind the generic head-pose estimate (estimateHeadPose).
//
// The head poses of this project, and why there is more than one:
//  - ShapeState::pose() (shape_model_3d.h): the pose of a fitted 3D shape model. Every pose in a
//    FaceFit comes from it: the 2.5D AAM fitter's state, or ShapeModel3D::fitLandmarks of dlib's
//    points on the person's 3D model (or, without one, on genericRigidModel());
//  - estimateHeadPose (below): that same fitLandmarks + pose() on genericRigidModel(), for
//    callers without a tracker (tests, tools): it equals the tracker's dlib pose when no person
//    model is loaded;
//  - legacyYawPitch (below): a different estimator by design, the six-point template fit of the
//    models calibrated before issue 10, kept only so that their pose component
//    (PersonModel::poseToAppearance) reads as it was calibrated. Its angles are not in the
//    renderer convention and carry no roll.
//
// The values are the project's default avatar's landmark vertices (a stylised head, so the
// proportions are plausible rather than measured; a person's model refines them from video).
#pragma once

#include <Eigen/Core>

#include "analysis/aam/shape_alignment.h"
#include "analysis/fitting/head_pose.h"
#include "analysis/fitting/shape_model_3d.h"

namespace mimic::analysis {

// 204 interleaved values (x0, y0, z0, ...) in the image frame of head_pose.h (x right, y down,
// z away from the camera), metres, the face looking at the camera.
Eigen::VectorXf genericFaceTemplate3d();

// Head pose of a 68-point face without a person model: the generic template fitted to the
// points by a rigid weak-perspective pose (ShapeModel3D::fit with no modes). Angles in the
// renderer convention of head_pose.h; absolute angles carry the template's bias (a person's
// face is not the template), so thresholds should be relative to the person's usual pose.
// Thread-safe.
HeadPose estimateHeadPose(const Shape68& landmarksPx);

// The generic template as a rigid 3D shape model (normalised by normaliseShape3d, no modes): the
// model of estimateHeadPose, and the tracker's when no person model has a 3D shape. Built once;
// thread-safe.
const ShapeModel3D& genericRigidModel();

// Yaw and pitch (degrees) of the six-point template fit that models before issue 10 used for
// their pose component (PersonModel::poseToAppearance of non-pose-free models): kept so that
// their readings do not change. New code uses estimateHeadPose or a ShapeState's pose.
Eigen::Vector2f legacyYawPitch(const Shape68& landmarksPx);

}  // namespace mimic::analysis
