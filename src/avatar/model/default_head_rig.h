// Internal to the default head generator (default_head.cpp): the rig that places every skin
// vertex for given ARKit control values. Not a public API.
#pragma once

#define GLM_ENABLE_EXPERIMENTAL
#include <glm/glm.hpp>
#include <glm/gtx/rotate_vector.hpp>

namespace mimic::avatar::head {

using glm::vec3;
using glm::vec4;
constexpr float kPi = 3.14159265358979f;

// Face layout (metres). The eye line is y = 0; the face looks along +z; Left = +x.
constexpr float kEyeX = 0.032f, kEyeY = 0.0f, kEyeW = 0.0122f, kEyeR = 0.0124f;
constexpr float kLidGap = 0.0011f;  // the lids' skin rides this far above the eyeball
constexpr float kMouthY = -0.064f, kMouthW = 0.0255f;
constexpr float kLidFalloff = 0.019f;

// Which copy of a seam vertex (eye and mouth openings are duplicated grid rows).
enum Side { kNone = 0, kUpper = 1, kLower = 2 };

// The 52 controls, indexed like kArkitNames.
struct Controls {
  float w[52] = {};
  float operator()(const char* name) const;  // aborts on a name that is not ARKit's
};

struct SkinSample {
  vec3 pos;
  vec4 color;  // linear RGBA
};

float smooth01(float e0, float e1, float x);
float gauss(float dx, float dy, float rx, float ry);
float upperLipHeight(float x);
float lowerLipHeight(float x);
float eyeCenterZ();
float browY(float bx);  // brow centre line height; bx = -1 inner .. 1 outer end
vec3 baseHead(float theta, float phi);
SkinSample skin(float theta, float phi, Side side, const Controls& c);

}  // namespace mimic::avatar::head
