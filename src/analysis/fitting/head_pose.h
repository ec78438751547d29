// Rigid head pose of a weak-perspective (scaled-orthographic) camera, and its angle convention.
//
// Two frames are involved:
//  - the image frame, where the 3D face models of this folder live: x right, y down, z away from
//    the camera (right-handed). A model point X projects to the image point
//    x = scale * (R X).xy + (txPx, tyPx); depth is dropped (weak perspective: the face is far
//    from the camera compared with its own depth, accurate to a few degrees for a webcam at
//    arm's length).
//  - the renderer's frame (render/gl: x right, y up, z towards the viewer). The angles are given
//    there, so that an avatar copies them unchanged: R_render = Ry(yaw) Rx(pitch) Rz(roll).
//    yaw > 0 turns the face towards the image right (the head's own left), pitch > 0 tilts it
//    down, roll > 0 turns it counter-clockwise on screen. The image-frame rotation is
//    R = F R_render F with F = diag(1, -1, -1).
// All functions are pure and thread-safe.
#pragma once

#include <Eigen/Core>

namespace mimic::analysis {

struct HeadPose {
  float yawDeg = 0, pitchDeg = 0, rollDeg = 0;  // renderer convention (above)
  float scale = 1;                              // model units -> image pixels
  float txPx = 0, tyPx = 0;                     // image position of the model origin
};

// Image-frame rotation of the given renderer-convention angles, and back. poseAngles()
// requires a rotation matrix; at pitch = +-90 degrees yaw and roll are not separable (roll = 0).
Eigen::Matrix3f rotationFromAngles(float yawDeg, float pitchDeg, float rollDeg);
void anglesFromRotation(const Eigen::Matrix3f& imageFrameRotation, float& yawDeg, float& pitchDeg,
                        float& rollDeg);

// The nearest rotation matrix (orthonormal, det +1) to a 3x3 matrix, by SVD.
Eigen::Matrix3f nearestRotation(const Eigen::Matrix3f& m);

// Rodrigues: exp of the skew matrix of w (radians).
Eigen::Matrix3f rotationExp(const Eigen::Vector3f& w);

}  // namespace mimic::analysis
