// Adds mimic's avatar motion to a glTF 2.0 document as ONE animation, and reads/writes the
// documents it animates (what `mimic export-gltf` is built on).
//
// addAnimation(model, track):
//   * morph weights: a channel (path "weights") on every node instancing a mesh with morph
//     targets; its sampler's output is frames x targets floats in that mesh's target order.
//     A target is named as avatar/model/gltf_loader.cpp names it (mesh.extras.targetNames, else
//     "<mesh name>_target<t>", the mesh name "mesh<index>" when empty) and takes the track's
//     channel of the same name, else the channel with the same canonical ARKit name
//     (canonicalArkitName); a target with neither keeps the mesh's default weight (counted).
//   * head rotation: a channel (path "rotation") on the head node: an exact "Head", else a name
//     equal to "head" in any case, else the VRM humanoid head bone (VRM 0.x or VRMC_vrm 1.0),
//     else a name ending in "head" after a ':', '_', '.', ' ' or '|' separator (e.g.
//     "mixamorig:Head", "J_Bip_C_Head"). With none, a new root node "mimic_head" parents the
//     default scene's root nodes and is animated. The renderer's head rotation
//     (render/gl/avatar_renderer.cpp: R = Ry(yaw) Rx(pitch) Rz(roll), degrees, right-handed, in
//     world space, +Y up, the face along +Z, as glTF) is applied in world space to the node's
//     rest pose: local = P^-1 R P q0, P the parents' rest world rotation, q0 the node's rest
//     rotation. A node given as a matrix is decomposed into TRS (glTF forbids animating a
//     matrix). The renderer turns about a neck pivot; the node turns about its own origin.
//   * both samplers LINEAR, sharing one input accessor (seconds, min/max set); the data goes to
//     buffer 0 (created if absent; a .gltf's external buffer 0 is embedded).
// Errors: an empty or inconsistent track, times not strictly increasing, a model with no node to
// animate. Thread safety: no shared state.
#pragma once

#include <tiny_gltf.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "avatar/avatar_pose.h"
#include "avatar/model/gltf_export.h"
#include "core/error.h"

namespace mimic::avatar {

// The glTF quaternion of the renderer's head rotation: avatar::headQuaternion (avatar_pose.h).

// Adds one animation named `name` (keys at (timesUs - timesUs[0]) / 1e6 s).
core::Result<AnimationSummary> addAnimation(tinygltf::Model& model, const AnimationTrack& track,
                                            const std::string& name = "mimic");

// Loads a .glb or .gltf keeping everything (skins, textures, animations, extensions): images are
// not decoded; a .gltf's external images are moved into buffer 0 so the .glb is self-contained;
// an EXT_meshopt_compression .glb is decoded (meshopt_decode.h: written uncompressed).
// Errors name the file: "<path>: not a loadable glTF file: <tinygltf's reason>".
core::Result<tinygltf::Model> loadGltfDocument(const std::string& path);

// Serialises as a .glb and writes it atomically (core/atomic_file.h). Images are written as
// they are (bufferView or uri), never re-encoded.
core::Result<void> writeGlb(const tinygltf::Model& model, const std::string& path);

}  // namespace mimic::avatar
