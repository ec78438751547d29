// The avatar's 68 iBUG landmark vertices in a file of their own: a sidecar written by hand for
// an avatar whose glTF does not record them, and the cache of the ones found automatically
// (avatar/retarget/correspondence.h). One small JSON format for both, version 1:
//
//   {
//     "format": "mimic.avatar_landmarks",
//     "version": 1,
//     "avatar_hash": "fnv1a64:0123456789abcdef",   // optional in a sidecar; the cache's key
//     "source": "hand",                             // free text: "hand", "detected", ...
//     "landmarks": [                                // exactly 68, 0-based iBUG order
//       {"mesh": "Wolf3D_Head", "primitive": 0, "vertex": 3021},
//       {"mesh": 2, "vertex": 17},                  // mesh by index; primitive defaults to 0
//       ...
//     ]
//   }
//
// "mesh" is the glTF mesh name (or its index in the file's meshes array), "primitive" the
// primitive's index in that mesh, "vertex" the vertex index in that primitive (what glTF
// viewers and Blender's glTF import show). Unknown keys are ignored (room for comments).
// Errors name the file and the entry: "x.landmarks.json: landmarks[12]: vertex 99999 out of
// range (mesh Wolf3D_Head primitive 0 has 4120 vertices)".
//
// Thread safety: plain functions, re-entrant.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avatar/model/avatar_model.h"
#include "core/error.h"

namespace mimic::avatar {

inline constexpr const char* kLandmarkFileFormat = "mimic.avatar_landmarks";
inline constexpr int kLandmarkFileVersion = 1;

struct LandmarkFile {
  std::vector<VertexRef> landmarks;  // 68, validated against the model
  std::string avatarHash;            // "" when the file has none
  std::string source;
};

// Parses `text` (read from `name`, used in messages) and checks every entry against `model`.
core::Result<LandmarkFile> parseLandmarkFile(const std::string& text, const std::string& name,
                                             const AvatarModel& model);
core::Result<LandmarkFile> readLandmarkFile(const std::string& path, const AvatarModel& model);
// The JSON text of `file` (meshes by name when the name is unique in the model, else by index).
std::string formatLandmarkFile(const LandmarkFile& file, const AvatarModel& model);
// Written atomically (core/atomic_file.h); creates missing parent folders.
core::Result<void> writeLandmarkFile(const std::string& path, const LandmarkFile& file,
                                     const AvatarModel& model);

// "fnv1a64:<16 hex digits>" of the file's bytes: the cache key of an avatar (an edited file has
// another hash).
core::Result<std::string> hashFileContent(const std::string& path);
// "<avatar>.landmarks.json": where a hand-written sidecar is looked for, beside the avatar
// ("heads/anna.glb" -> "heads/anna.landmarks.json").
std::string sidecarPathFor(const std::string& avatarPath);

}  // namespace mimic::avatar
