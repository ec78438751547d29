// Where an avatar's 68 landmark vertices come from (issue 11 item 3), in this order:
//   1. the glTF file itself (extras "mimic_ibug68": the generated default head);
//   2. a sidecar written by hand (avatar/model/landmark_file.h): the file given
//      (--avatar-landmarks), else "<avatar>.landmarks.json" beside the avatar when it exists;
//   3. found automatically (landmark_finder.h) and cached: the cache file is
//      <cache dir>/landmarks/<content hash>-v<kFinderVersion>.json, cache dir $XDG_CACHE_HOME/mimic
//      or ~/.cache/mimic, keyed by the hash of the avatar file's bytes so an edited avatar is
//      solved again; written atomically. A cache that cannot be read, is corrupt or names another
//      hash is ignored with a warning and replaced. When the detector found no face, that is
//      remembered beside it (<hash>-v<version>.noface, the message), so it is not rendered again.
// resolveLandmarks() fills model.landmarks; when no route applies (no face found on the render,
// no OpenGL), the model keeps no landmarks and the result's message says why (the avatar driver
// then keeps its other routes: ARKit names, emotion morphs, head pose).
//
// Thread safety: re-entrant; creates (and destroys) its own hidden GL context when it renders,
// so call it before another context is made current on this thread, or make that one current
// again afterwards.
#pragma once

#include <string>
#include <vector>

#include "avatar/model/avatar_model.h"
#include "core/error.h"
#include "render/gl/landmark_finder.h"

namespace mimic::render {

// Bumped when the finder changes in a way that changes its answers: old caches are not read.
inline constexpr int kFinderVersion = 1;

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
  LandmarkSearchOptions search;
};

struct Correspondence {
  LandmarkSource source = LandmarkSource::kNone;
  std::string path;       // the sidecar or cache file read or written ("" for kFile / kNone)
  bool rendered = false;  // the automatic route ran (a render and a detection happened)
  double seconds = 0;     // time spent in the automatic route
  std::string message;    // one line for the log: where the landmarks come from, or why none
  std::vector<std::string> warnings;  // ignored cache, cache not written
};

// $XDG_CACHE_HOME/mimic, else $HOME/.cache/mimic, else "" (no cache).
std::string defaultCacheDir();
// The cache file for an avatar of content hash `hash` ("fnv1a64:..."), under `cacheDir`.
std::string landmarkCachePath(const std::string& cacheDir, const std::string& hash);

// Fills model.landmarks from the first route that applies. Fails only on a sidecar that is bad
// (a user's mistake, named with its file and entry) or given but missing.
core::Result<Correspondence> resolveLandmarks(avatar::AvatarModel& model,
                                              const CorrespondenceOptions& options = {});

}  // namespace mimic::render
