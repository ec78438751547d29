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
//
// glLandmarkFinder() hands this finder to the correspondence policy (where landmarks come from:
// file, sidecar, cache, or this finder; avatar/retarget/correspondence.h).
#pragma once

#include <string>
#include <vector>

#include "analysis/landmarks/shape68.h"
#include "avatar/model/avatar_model.h"
#include "avatar/retarget/correspondence.h"
#include "core/error.h"

namespace mimic::render {

// Bumped when the finder changes in a way that changes its answers: old caches are not read.
inline constexpr int kFinderVersion = 1;

struct LandmarkSearchOptions {
  int renderSidePx = 640;  // square render (dlib's detector finds faces of 80 px and more)
  std::string predictorPath = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
};

// Fails with a message naming the avatar when the render shows no face the detector finds
// (e.g. a robot; the message then contains avatar::kNoFaceFound), when the detector model is
// missing, or when the avatar has no mesh.
core::Result<avatar::FoundLandmarks> findLandmarks(const avatar::AvatarModel& model,
                                                   const LandmarkSearchOptions& options = {});

// findLandmarks as the correspondence policy's automatic route (version kFinderVersion). Each
// call creates (and destroys) its own hidden GL context and makes it current; fails with the
// avatar's name and the reason when no context can be made (no OpenGL).
// Thread safety: re-entrant; call it before another context is made current on this thread, or
// make that one current again afterwards.
avatar::LandmarkFinder glLandmarkFinder(const LandmarkSearchOptions& options = {});

// The meshes landmarks are picked on (see the top of this file); exposed for the tests.
std::vector<int> skinMeshes(const avatar::AvatarModel& model);
// The model with only its morph-target meshes drawn (face, eyes, teeth; not glasses, hair or
// body), framed as the whole model is with Framing::kFace: the depth pass sees the face.
avatar::AvatarModel faceOnlyModel(const avatar::AvatarModel& model);

}  // namespace mimic::render
