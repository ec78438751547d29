// The default head's rig: the skin surface as a function of grid angles, seam side and the 52
// ARKit controls. See default_head.h for the whole design.
// The head is a latitude/longitude grid deformed by smooth analytic feature fields (nose,
// brows, cheeks, lips, chin, hair). The eye and mouth openings are seams in the grid: rows whose
// vertices are duplicated for the upper and lower side, so lids and lips can part. Every ARKit
// blendshape is the difference between the rig evaluated with that one control at 1 and the
// neutral rig, so all 52 targets are consistent, smooth, region-weighted displacement fields.
// Separate primitives: eyeballs (sclera, iris, pupil as vertex colours on rings around the
// gaze axis), teeth (upper fixed, lower on the jaw) and the mouth interior.
// Mesh extras: targetNames (three.js convention) and mimic_ibug68 (the 68 iBUG landmarks as
// vertex indices of primitive 0, 0-based iBUG order). Deterministic: same output every run.
// Units: metres; +Y up; the face looks along +Z; "Left" = the avatar's own left = +X.
#include "avatar/model/default_head_rig.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <spdlog/spdlog.h>
#include <string>

#include "avatar/model/arkit_names.h"

namespace mimic::avatar::head {


float Controls::operator()(const char* name) const {
  for (size_t i = 0; i < kArkitNames.size(); ++i)
    if (kArkitNames[i] == name) return w[i];
  // A broken contract (a name misspelt in the rig's code), not a user's input: log and stop.
  spdlog::critical("default head rig: unknown control {}", name);
  std::abort();
}

float smooth01(float e0, float e1, float x) {
  float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}
float gauss(float dx, float dy, float rx, float ry) {
  return std::exp(-(dx * dx) / (rx * rx) - (dy * dy) / (ry * ry));
}
float smax(float a, float b, float k) {
  float h = std::clamp(0.5f + 0.5f * (a - b) / k, 0.0f, 1.0f);
  return b + (a - b) * h + k * h * (1 - h);
}


// Head shape before features, from grid angles: theta from the top, phi around (0 = front).
vec3 baseHead(float theta, float phi) {
  const float c = std::cos(theta), s = std::sin(theta);
  // Vertical profile: cranium above the eye line, a longer, boxier lower face.
  float y = c >= 0 ? 0.108f * c : -0.128f * std::pow(-c, 0.85f);
  float rx = 0.074f, rzf = 0.090f, rzb = 0.102f;
  float sx = s, sz = s;
  if (y < 0) {
    // Jaw: narrower and shallower towards the chin.
    float t = smooth01(-0.01f, -0.125f, y);
    rx *= 1.0f - 0.40f * t * t;
    rzb *= 1.0f - 0.35f * t;
    sx = std::pow(s, 0.8f);
    sz = std::pow(s, 0.6f);
  }
  float cp = std::cos(phi), sp = std::sin(phi);
  float rz = cp >= 0 ? rzf : rzb;
  vec3 p(rx * sx * sp, y, rz * sz * cp - 0.006f);
  // Flatten the front a little (faces are flatter than ellipsoids) and the sides of the skull.
  if (cp > 0) p.z -= 0.010f * cp * cp * cp * sz * (1 - smooth01(0.0f, 0.11f, y) * 0.3f);
  // Neck: below the jaw the surface turns into a cylinder going down.
  const float tn = smooth01(0.70f * kPi, 0.86f * kPi, theta);
  if (tn > 0) {
    float yn = -0.105f - (theta - 0.70f * kPi) * 0.13f;
    vec3 neck(0.046f * sp, yn, -0.016f + 0.050f * cp);
    p = glm::mix(p, neck, tn);
  }
  return p;
}

float hairline(float phi) {
  float back = std::pow((1 - std::cos(phi)) / 2, 0.7f);
  return 0.070f - 0.125f * back;
}


float nose(float x, float y) {
  // Bridge from y = +0.012 down to the tip at y = -0.030; underside back to y = -0.043.
  float h = 0, w = 0.009f;
  if (y > -0.030f) {
    float t = std::clamp((0.014f - y) / 0.044f, 0.0f, 1.0f);  // 0 top .. 1 tip
    h = 0.004f + 0.016f * t * t + 0.002f * t;
    w = 0.007f + 0.006f * t;
    h *= smooth01(0.022f, 0.006f, y);
  } else {
    float t = smooth01(-0.030f, -0.044f, y);
    h = 0.022f * (1 - t * t);
    w = 0.013f;
  }
  float ridge = h * std::exp(-(x * x) / (w * w));
  float tip = 0.004f * gauss(x, y + 0.030f, 0.009f, 0.008f);
  float alae = 0.0085f * (gauss(x - 0.0155f, y + 0.037f, 0.0075f, 0.0065f) +
                          gauss(x + 0.0155f, y + 0.037f, 0.0075f, 0.0065f));
  return ridge + tip + alae;
}

// Upper lip outline above the mouth line, and lower lip outline below it (heights, metres).
float upperLipHeight(float x) {
  float s = std::clamp(std::abs(x) / kMouthW, 0.0f, 1.0f);
  float bow = 0.0022f * gauss(std::abs(x) - 0.0065f, 0, 0.005f, 1);
  return (0.0075f * std::pow(1 - s * s, 0.6f) + bow - 0.0012f * gauss(x, 0, 0.003f, 1));
}
float lowerLipHeight(float x) {
  float s = std::clamp(std::abs(x) / (kMouthW * 0.95f), 0.0f, 1.0f);
  return 0.0105f * std::pow(1 - s * s, 0.7f);
}

// Static relief of the face along +z: nose, cheekbones, brow ridge, sockets, chin, lips.
float staticDz(float x0, float y0, float front) {
  const float ax = std::abs(x0);
  float dz = 0;
  dz += front * nose(x0, y0);
  dz += front * 0.007f * gauss(ax - 0.040f, y0 + 0.030f, 0.020f, 0.016f);   // cheekbones
  dz += front * 0.006f * gauss(x0, y0 - 0.024f, 0.050f, 0.010f);           // brow ridge
  dz -= front * 0.006f * gauss(ax - kEyeX, y0 - 0.002f, 0.016f, 0.011f);   // eye sockets
  dz -= front * 0.003f * gauss(ax - 0.013f, y0 - 0.010f, 0.006f, 0.010f);  // sides of the bridge
  dz += front * 0.009f * gauss(x0, y0 + 0.106f, 0.016f, 0.014f);           // chin
  dz -= front * 0.0035f * gauss(x0, y0 + 0.085f, 0.016f, 0.004f);          // chin crease
  dz -= front * 0.003f * gauss(ax - 0.030f, y0 + 0.046f, 0.008f, 0.020f);  // nasolabial groove
  // Muzzle: the mouth region sits forward of the cheeks.
  dz += front * 0.010f * gauss(x0, y0 - kMouthY, 0.032f, 0.026f);
  // Lips: upper and lower bulges meeting at the mouth line, a crease exactly on the seam.
  const float dy = y0 - kMouthY;
  const float uh = upperLipHeight(x0), lh = lowerLipHeight(x0);
  const float inMouth = 1 - smooth01(kMouthW * 0.85f, kMouthW * 1.15f, ax);
  float lipU = dy >= 0 ? 0.0045f * std::pow(std::sin(std::clamp(dy / (uh + 0.0025f), 0.0f, 1.0f) * kPi * 0.75f + 0.35f), 1.0f) *
                             smooth01(uh + 0.004f, uh, dy)
                       : 0;
  float lipL = dy <= 0 ? 0.0050f * std::sin(std::clamp(-dy / (lh + 0.002f), 0.0f, 1.0f) * kPi * 0.8f + 0.3f) *
                             smooth01(lh + 0.004f, lh, -dy)
                       : 0;
  dz += front * inMouth * (lipU + lipL - 0.0022f * std::exp(-dy * dy / (0.0012f * 0.0012f)));
  return dz;
}

float browY(float bx) {
  return 0.0195f + 0.004f * (1 - bx * bx) - 0.003f * std::max(bx, 0.0f) + 0.001f * bx;
}

// Depth of the eyeball centres: the eye front protrudes a little from the socket surface.
float eyeCenterZ() {
  static const float z = [] {
    float phi = std::asin(kEyeX / 0.074f);
    vec3 p = baseHead(kPi / 2, phi);
    return p.z + staticDz(p.x, 0, smooth01(0.0f, 0.6f, std::cos(phi))) - kEyeR + 0.0042f;
  }();
  return z;
}

// The skin surface point for grid angles, the seam side and the controls.
SkinSample skin(float theta, float phi, Side side, const Controls& c) {
  vec3 p = baseHead(theta, phi);
  const float x0 = p.x, y0 = p.y;
  const float front = smooth01(0.0f, 0.6f, std::cos(phi));
  const float ax = std::abs(x0), sgn = x0 >= 0 ? 1.0f : -1.0f;
  const char* L = sgn > 0 ? "Left" : "Right";
  auto ctl = [&](const char* base) { return c((std::string(base) + L).c_str()); };
  const float eyeXc = sgn * kEyeX;

  const float dy = y0 - kMouthY;
  const float uh = upperLipHeight(x0), lh = lowerLipHeight(x0);
  const float inMouth = 1 - smooth01(kMouthW * 0.85f, kMouthW * 1.15f, ax);
  p.z += staticDz(x0, y0, front);
  // Ears flattened: the head's sides are a bit flat just above the jaw.
  // ---- hair: volume and colour above the hairline
  const float hl = hairline(phi);
  const float hair = smooth01(hl - 0.004f, hl + 0.008f, y0 + 0.010f * std::abs(std::sin(phi)) * 0);
  {
    vec3 n = glm::normalize(vec3(p.x / 0.074f, std::max(p.y, 0.0f) / 0.108f, (p.z + 0.006f) / 0.095f));
    p += n * (0.007f * hair * (0.45f + 0.55f * smooth01(0.2f, -0.6f, std::cos(phi))));
  }

  // ---- colour
  vec3 skinCol(0.60f, 0.35f, 0.25f);
  skinCol = glm::mix(skinCol, vec3(0.64f, 0.28f, 0.22f), 0.35f * gauss(ax - 0.043f, y0 + 0.036f, 0.016f, 0.014f));
  skinCol = glm::mix(skinCol, vec3(0.62f, 0.31f, 0.24f), 0.3f * gauss(x0, y0 + 0.026f, 0.008f, 0.01f));  // nose tip
  float lipMask = 0;
  if (dy >= 0) lipMask = smooth01(uh + 0.0016f, uh - 0.0012f, dy);
  else lipMask = smooth01(lh + 0.0018f, lh - 0.0012f, -dy);
  lipMask *= 1 - smooth01(kMouthW * 0.93f, kMouthW * 1.02f, ax);
  skinCol = glm::mix(skinCol, vec3(0.42f, 0.12f, 0.11f), lipMask * front);
  // Brows: arch from the inner end (thick) to the outer end (thin).
  const float bx = (ax - kEyeX) / 0.021f;  // -1 inner .. 1 outer
  const float by = browY(bx);
  const float browT = 0.0030f - 0.0012f * bx;
  float brow = smooth01(1.2f, 0.9f, std::abs(bx)) * smooth01(browT + 0.0016f, browT - 0.0010f, std::abs(y0 - by));
  brow *= front;
  skinCol = glm::mix(skinCol, vec3(0.16f, 0.09f, 0.055f), 0.92f * brow);
  p.z += 0.0012f * brow;
  const vec3 hairCol(0.055f, 0.032f, 0.018f);
  skinCol = glm::mix(skinCol, hairCol, hair);
  // Soft occlusion under the jaw and in the eye sockets reads as form under frontal light.
  skinCol *= 1 - 0.35f * smooth01(-0.112f, -0.135f, y0) * smooth01(-0.20f, -0.14f, y0) * front;
  skinCol *= 1 - 0.12f * front * gauss(ax - kEyeX, y0 - 0.006f, 0.016f, 0.010f);
  // Nostrils.
  skinCol *= 1 - 0.8f * front * (gauss(ax - 0.0085f, y0 + 0.0425f, 0.0034f, 0.0016f));

  // ---- expression fields (the rest of the function is zero at neutral)
  vec3 d(0);
  // Brows.
  const float browRegion = front * gauss(ax - kEyeX, y0 - 0.021f, 0.030f, 0.022f) * smooth01(-0.004f, 0.008f, y0);
  const float inner = gauss(ax - 0.012f, y0 - 0.022f, 0.014f, 0.024f) * smooth01(-0.002f, 0.010f, y0) * front;
  const float outer = gauss(ax - 0.050f, y0 - 0.016f, 0.016f, 0.020f) * smooth01(-0.004f, 0.008f, y0) * front;
  d.y += 0.0065f * c("browInnerUp") * inner;
  d.x -= sgn * 0.0012f * c("browInnerUp") * inner;
  d.y -= 0.0045f * ctl("browDown") * browRegion;
  d.x -= sgn * 0.0025f * ctl("browDown") * inner;
  d.z += 0.0015f * ctl("browDown") * inner;
  d.y += 0.0065f * ctl("browOuterUp") * outer;
  // Cheeks.
  const float cheek = front * gauss(ax - 0.040f, y0 + 0.030f, 0.018f, 0.016f);
  d.y += 0.0040f * ctl("cheekSquint") * cheek;
  d.z += 0.0020f * ctl("cheekSquint") * cheek;
  const float puff = front * gauss(ax - 0.042f, y0 + 0.058f, 0.020f, 0.022f);
  d.x += sgn * 0.0075f * c("cheekPuff") * puff;
  d.z += 0.0030f * c("cheekPuff") * puff;
  // Nose sneer: the wings and the upper lip beside them rise.
  const float sneer = front * gauss(ax - 0.015f, y0 + 0.032f, 0.010f, 0.014f);
  d.y += 0.0035f * ctl("noseSneer") * sneer;
  d.z += 0.0010f * ctl("noseSneer") * sneer;
  // Mouth corners and lips.
  const float corner = front * gauss(ax - kMouthW, dy, 0.016f, 0.016f);
  const float lips = front * gauss(x0, dy, 0.030f, 0.014f);
  const float sideW = smooth01(-0.02f, 0.02f, sgn * x0 / kMouthW * 0.02f);  // 1 on this side
  const float upperSide = (side == kUpper || (side == kNone && dy > 0)) ? 1.0f : 0.0f;
  const float lowerSide = 1 - upperSide;
  float smile = ctl("mouthSmile");
  d += vec3(sgn * 0.0055f, 0.0065f, -0.0030f) * (smile * corner);
  d += vec3(0, 0.0035f, 0.0025f) * (smile * cheek);
  float frown = ctl("mouthFrown");
  d += vec3(sgn * 0.0015f, -0.0055f, -0.0005f) * (frown * corner);
  float stretch = ctl("mouthStretch");
  d += vec3(sgn * 0.0070f, -0.0020f, -0.0030f) * (stretch * corner);
  float dimple = ctl("mouthDimple");
  d += vec3(sgn * 0.0030f, 0.0005f, -0.0045f) * (dimple * gauss(ax - kMouthW - 0.003f, dy, 0.008f, 0.010f) * front);
  const float lipsNear = front * gauss(x0, dy, 0.028f, 0.010f);
  d.x -= 0.45f * x0 * c("mouthPucker") * lips;
  d.z += 0.0080f * c("mouthPucker") * lipsNear;
  d.x -= 0.35f * x0 * c("mouthFunnel") * lips;
  d.z += 0.0060f * c("mouthFunnel") * lipsNear;
  d.y += (upperSide * 0.0032f - lowerSide * 0.0042f) * c("mouthFunnel") * lipsNear * inMouth;
  float press = ctl("mouthPress") * lipsNear * sideW;
  d.y += (upperSide * -0.0012f + lowerSide * 0.0015f) * press;
  d.z -= 0.0018f * press;
  const float lowerLip = front * lowerSide * gauss(x0, dy + 0.004f, 0.026f, 0.007f);
  const float upperLip = front * upperSide * gauss(x0, dy - 0.004f, 0.026f, 0.006f);
  d += vec3(0, 0.0025f, -0.0045f) * (c("mouthRollLower") * lowerLip);
  d += vec3(0, -0.0020f, -0.0040f) * (c("mouthRollUpper") * upperLip);
  d += vec3(0, 0.0030f, 0.0010f) * (c("mouthShrugUpper") * upperLip);
  d += vec3(0, 0.0035f, 0.0015f) * (c("mouthShrugLower") * front * gauss(x0, dy + 0.015f, 0.026f, 0.016f));
  d.y += 0.0050f * ctl("mouthUpperUp") * upperLip * gauss(ax - 0.011f, 0, 0.014f, 1) * sideW;
  d.y -= 0.0055f * ctl("mouthLowerDown") * lowerLip * gauss(ax - 0.011f, 0, 0.014f, 1) * sideW;
  d.x += 0.0060f * (c("mouthLeft") - c("mouthRight")) * front * gauss(x0, dy, 0.035f, 0.022f);
  // Jaw: the lower face rotates about an axis near the ears.
  const float jawSide = 1 - smooth01(0.050f, 0.078f, ax);
  float jawW = (1 - smooth01(kMouthY - 0.010f, kMouthY + 0.012f, y0)) * jawSide * smooth01(-0.045f, 0.02f, p.z);
  if (side == kLower || (side == kNone && dy <= 0 && ax < kMouthW)) jawW = std::max(jawW, inMouth * jawSide);
  if (side == kUpper) jawW *= 1 - inMouth;
  jawW *= 1 - smooth01(-0.135f, -0.19f, y0);  // the neck stretches, its base stays
  const vec3 pivot(0, -0.012f, -0.025f);
  const float jawAngle = 0.30f * c("jawOpen");
  vec3 rotated = glm::rotateX(p - pivot, jawAngle) + pivot;
  d += (rotated - p) * jawW;
  d += vec3(0.006f * (c("jawLeft") - c("jawRight")), 0, 0.006f * c("jawForward")) * jawW;
  // mouthClose: lips meet while the jaw is open (cancels the jaw on the lips only).
  vec3 closeRot = glm::rotateX(p - pivot, -0.30f) + pivot;
  d += (closeRot - p) * (c("mouthClose") * lowerSide * front * gauss(x0, dy + 0.005f, 0.030f, 0.010f));
  p += d;

  // ---- eyes: lid heights set the opening; the skin there wraps the eyeball.
  const float ex = (x0 - eyeXc) / kEyeW * sgn;  // -1 inner .. 1 outer
  const float ey = y0 - kEyeY;
  if (std::abs(ex) < 1.6f && std::abs(ey) < kLidFalloff && std::cos(phi) > 0) {
    const float s = std::clamp(std::abs(ex + 0.08f), 0.0f, 1.0f);
    const float shape = std::pow(std::max(0.0f, 1 - s * s), 0.75f);
    float up = 0.0057f * shape * (1 - 0.15f * ex);
    float lo = 0.0040f * shape * (1 + 0.1f * ex);
    float blink = ctl("eyeBlink"), wide = ctl("eyeWide"), squint = ctl("eyeSquint");
    const float closed = -0.0012f * shape;
    up *= 1 + 0.35f * wide - 0.18f * squint;
    lo *= 1 + 0.10f * wide - 0.55f * squint - 0.25f * ctl("cheekSquint") - 0.2f * smile;
    up = up + (closed - up) * std::min(blink, 1.0f);
    lo = lo + (-closed - lo) * std::min(blink, 1.0f);
    // Brows drag the upper lid a little.
    up += 0.0015f * ctl("browOuterUp") * std::max(ex, 0.0f) + 0.001f * c("browInnerUp") * std::max(-ex, 0.0f);
    up -= 0.0012f * ctl("browDown");
    const bool upper = side == kUpper || (side == kNone && ey > 0);
    float e = std::abs(ey) / kLidFalloff;
    if (upper) p.y += up * (1 - e) * (1 - e);
    else p.y -= lo * (1 - e) * (1 - e);
    const vec3 eyeC(eyeXc, kEyeY, eyeCenterZ());
    const float rr = kEyeR + kLidGap;
    const float qx = p.x - eyeC.x, qy = p.y - eyeC.y;
    const float q2 = qx * qx + qy * qy;
    if (q2 < rr * rr) {
      // Fade the wrap out towards the rim of the eyeball so the skin stays continuous.
      float zl = eyeC.z + std::sqrt(rr * rr - q2);
      float fade = smooth01(rr, rr * 0.75f, std::sqrt(q2));
      p.z = glm::mix(p.z, smax(p.z, zl, 0.0035f), fade);
    }
    // Skin colour near the lid edge: a faint darker lash line on the upper lid.
    float edge = std::exp(-(ey * ey) / (0.0008f * 0.0008f)) * shape;
    if (upper) skinCol = glm::mix(skinCol, vec3(0.08f, 0.05f, 0.04f), 0.85f * edge);
    else skinCol = glm::mix(skinCol, vec3(0.50f, 0.26f, 0.22f), 0.4f * edge);
  }
  return {p, vec4(skinCol, 1)};
}

}  // namespace mimic::avatar::head
