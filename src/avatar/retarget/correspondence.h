// Where an avatar's 68 landmark vertices come from (issue 11 item 3), in this order:
//   1. the glTF file itself (extras "mimic_ibug68": the generated default head);
//   2. a sidecar written by hand (avatar/model/landmark_file.h): the file given
//      (--avatar-landmarks), else "<avatar>.landmarks.json" beside the avatar when it exists;
//   3. found automatically by the finder given (LandmarkFinder below; the project's is the GL
//      render + dlib finder, render::glLandmarkFinder in render/gl/landmark_finder.h) and
//      cached: the cache file is <cache dir>/landmarks/<content hash>-v<finder version>.json,
//      cache dir $XDG_CACHE_HOME/mimic or ~/.cache/mimic, keyed by the hash of the avatar file's
//      bytes so an edited avatar is solved again; written atomically. A cache that cannot be
//      read, is corrupt or names another hash is ignored with a warning and replaced. When the
//      finder found no face, that is remembered beside it (<hash>-v<version>.noface, the
//      message), so it is not rendered again.
// resolveLandmarks() fills model.landmarks; when no route applies (no face found on the render,
// no OpenGL, no finder), the model keeps no landmarks and the result's message says why (the
// avatar driver then keeps its other routes: ARKit names, emotion morphs, head pose).
//
// This is the policy alone: it knows no renderer (the finder is a callback), so it is tested on
// the CPU with a fake finder (tests/avatar/correspondence_test.cpp).
// Thread safety: re-entrant, as far as the finder is (see the finder's own note: the GL one
// makes a hidden context current on the calling thread).
#pragma once

#include <array>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "analysis/landmarks/shape68.h"
#include "avatar/model/avatar_model.h"
#include "core/error.h"

namespace mimic::avatar {

// What a finder returns: the vertices it chose and how it got there.
struct FoundLandmarks {
  std::vector<VertexRef> landmarks;          // 68, iBUG order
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

// A finder fails with this in its message when the avatar shows no face it can find (e.g. a
// robot): that answer is remembered (the .noface marker). Any other failure (no OpenGL, no
// detector model) is not: the next run tries again.
inline constexpr const char* kNoFaceFound = "finds no face";

// The automatic route: finds the 68 vertices of an avatar whose file and sidecar have none.
struct LandmarkFinder {
  int version = 0;  // bumped when the finder's answers change: old caches are not read
  // Empty: no automatic route.
  std::function<core::Result<FoundLandmarks>(const AvatarModel&)> find;
};

enum class LandmarkSource { kNone, kFile, kSidecar, kCache, kDetected };
const char* toString(LandmarkSource source);  // "none", "file", "sidecar", "cache", "detected"

// As the sidecar path: use no landmarks at all for an avatar whose file has none (an ARKit
// avatar is then driven by name from the default head).
inline constexpr const char* kNoLandmarks = "none";

struct CorrespondenceOptions {
  std::string sidecarPath;  // given by hand, or kNoLandmarks; empty: "<avatar>.landmarks.json" when
                            // it exists
  std::string cacheDir;     // empty: defaultCacheDir()
  bool detect = true;       // false: no automatic route (and no cache)
};

struct Correspondence {
  LandmarkSource source = LandmarkSource::kNone;
  std::string path;       // the sidecar or cache file read or written ("" for kFile / kNone)
  bool rendered = false;  // the automatic route ran (the finder was called)
  double seconds = 0;     // time spent in the automatic route
  std::string message;    // one line for the log: where the landmarks come from, or why none
  std::vector<std::string> warnings;  // ignored cache, cache not written
};

// $XDG_CACHE_HOME/mimic, else $HOME/.cache/mimic, else "" (no cache).
std::string defaultCacheDir();
// The cache file for an avatar of content hash `hash` ("fnv1a64:..."), under `cacheDir`, for
// the answers of a finder of version `finderVersion`.
std::string landmarkCachePath(const std::string& cacheDir, const std::string& hash,
                              int finderVersion);

// Fills model.landmarks from the first route that applies; `finder` is the automatic route
// (its version keys the cache; an empty `find` is no automatic route, as detect = false).
// Fails only on a sidecar that is bad (a user's mistake, named with its file and entry) or
// given but missing.
core::Result<Correspondence> resolveLandmarks(AvatarModel& model,
                                              const CorrespondenceOptions& options,
                                              const LandmarkFinder& finder);

}  // namespace mimic::avatar
