// Finds an avatar's 68 iBUG landmark vertices automatically (issue 11 item 3, the route for any
// glTF avatar whose file does not record them): the avatar is rendered frontally at rest (face
// framing, no head rotation), the project's 68-point detector (analysis::FaceTracker: dlib's
// HOG detector and shape predictor) runs on the render, the depth buffer under each point is
// unprojected to a rest-pose world point, and the nearest vertex of the skin mesh is taken.
// The depth comes from a second render of the face meshes only (faceOnlyModel), so glasses and
// hair in front of the face do not stand in for it.
//
// The skin mesh: among the meshes with morph targets (the face), those not named like eyes,
// teeth, tongue or lashes (RPM's EyeLeft / Wolf3D_Teeth, ...); without morph targets, all
// meshes. Points whose depth hits the eyes or teeth (eye corners, inner lips) get the nearest
// skin vertex; points on the silhouette (the jaw line) whose pixel is background take the
// nearest covered pixel within a few pixels.
//
// Requires a current OpenGL 3.3 context (GlContext) on the calling thread. Costs loading dlib's
// models, two renders, a depth read and one face detection: 1.3-4 s with Mesa's software
// renderer on a busy 2-core machine, mostly the model loading and the renders' uploads.
// Thread safety: re-entrant (no shared state) on the context's thread.
#pragma once

#include <array>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "analysis/landmarks/shape68.h"
#include "avatar/model/avatar_model.h"
#include "core/error.h"

namespace mimic::render {

struct LandmarkSearchOptions {
  int renderSidePx = 640;  // square render (dlib's detector finds faces of 80 px and more)
  std::string predictorPath = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
};

struct FoundLandmarks {
  std::vector<avatar::VertexRef> landmarks;  // 68, iBUG order
  analysis::Shape68 detectedPx = analysis::zeroShape68();  // the detector's points on the render
  cv::Mat render;                            // the frontal render the detector saw (BGR)
  double iodWorld = 0;                       // inter-ocular distance of the chosen vertices
  // Mean world distance between the unprojected points and their chosen vertices (how far the
  // depth hits are from the skin: eyes, teeth, background).
  double meanSnapWorld = 0;
  // Where the time went (s): loading dlib's models, the two renders (upload, draw, read back),
  // the detection, picking the vertices.
  double loadSeconds = 0, renderSeconds = 0, detectSeconds = 0, pickSeconds = 0;
};

// Fails with a message naming the avatar when the render shows no face the detector finds
// (e.g. a robot), when the detector model is missing, or when the avatar has no mesh.
core::Result<FoundLandmarks> findLandmarks(const avatar::AvatarModel& model,
                                           const LandmarkSearchOptions& options = {});

// The meshes landmarks are picked on (see the top of this file); exposed for the tests.
std::vector<int> skinMeshes(const avatar::AvatarModel& model);
// The model with only its morph-target meshes drawn (face, eyes, teeth; not glasses, hair or
// body), framed as the whole model is with Framing::kFace: the depth pass sees the face.
avatar::AvatarModel faceOnlyModel(const avatar::AvatarModel& model);

}  // namespace mimic::render
