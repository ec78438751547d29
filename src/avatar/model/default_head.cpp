#include "avatar/model/default_head.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "avatar/model/arkit_names.h"
#include "avatar/model/default_head_rig.h"

namespace mimic::avatar {
namespace {

using namespace head;


struct Part {
  std::vector<vec3> pos;
  std::vector<vec4> col;
  std::vector<uint32_t> tri;
  std::vector<std::pair<uint32_t, uint32_t>> weld;  // vertices that share a normal
};

std::vector<vec3> normalsOf(const Part& part, const std::vector<vec3>& pos) {
  std::vector<vec3> n(pos.size(), vec3(0));
  for (size_t t = 0; t < part.tri.size(); t += 3) {
    const vec3 &a = pos[part.tri[t]], &b = pos[part.tri[t + 1]], &c = pos[part.tri[t + 2]];
    vec3 f = glm::cross(b - a, c - a);
    for (int k = 0; k < 3; ++k) n[part.tri[t + k]] += f;
  }
  for (auto [a, b] : part.weld) n[a] = n[b] = n[a] + n[b];
  for (auto& v : n) v = glm::length(v) > 0 ? glm::normalize(v) : vec3(0, 1, 0);
  return n;
}

std::vector<float> warped(int n, float lo, float hi, const std::function<float(float)>& density) {
  const int kSteps = 4000;
  std::vector<float> cdf(kSteps + 1, 0);
  for (int i = 1; i <= kSteps; ++i)
    cdf[i] = cdf[i - 1] + density(lo + (hi - lo) * (i - 0.5f) / kSteps);
  std::vector<float> out(n);
  for (int k = 0; k < n; ++k) {
    float target = cdf[kSteps] * k / (n - 1);
    int i = static_cast<int>(std::lower_bound(cdf.begin(), cdf.end(), target) - cdf.begin());
    out[k] = lo + (hi - lo) * std::min(i, kSteps) / kSteps;
  }
  return out;
}

struct SkinVertex {
  float theta, phi;
  Side side;
};

struct Skin {
  std::vector<SkinVertex> verts;
  Part part;
  int eyeRow = 0, mouthRow = 0, cols = 0;
  std::vector<std::vector<uint32_t>> upper, lower;  // [row][col]
};

Skin makeSkinTopology() {
  Skin s;
  const int kCols = 140, kRows = 144;
  const float thetaMax = 0.93f * kPi;
  auto thetas = warped(kRows, 0, thetaMax, [](float t) {
    return 1 + 4.5f * smooth01(0.30f * kPi, 0.40f * kPi, t) * smooth01(0.80f * kPi, 0.68f * kPi, t);
  });
  auto phis = warped(kCols + 1, -kPi, kPi, [](float p) {
    return 1 + 3.5f * smooth01(0.55f * kPi, 0.30f * kPi, std::abs(p));
  });
  auto nearest = [&](float theta) {
    int best = 0;
    for (int j = 0; j < kRows; ++j)
      if (std::abs(thetas[j] - theta) < std::abs(thetas[best] - theta)) best = j;
    thetas[best] = theta;
    return best;
  };
  s.eyeRow = nearest(kPi / 2);
  s.mouthRow = nearest(std::acos(-std::pow(-kMouthY / 0.128f, 1 / 0.85f)));
  s.cols = kCols;
  s.upper.assign(kRows, std::vector<uint32_t>(kCols + 1));
  s.lower = s.upper;
  for (int j = 0; j < kRows; ++j)
    for (int i = 0; i <= kCols; ++i) {
      const float theta = thetas[j], phi = phis[i];
      vec3 b = baseHead(theta, phi);
      bool seam = false;
      if (j == s.eyeRow && std::cos(phi) > 0) {
        float ex = (std::abs(b.x) - kEyeX) / kEyeW;
        seam = std::abs(ex + 0.08f) < 0.999f;
      }
      if (j == s.mouthRow && std::cos(phi) > 0) seam = std::abs(b.x) < kMouthW * 0.985f;
      s.upper[j][i] = static_cast<uint32_t>(s.verts.size());
      s.verts.push_back({theta, phi, seam ? kUpper : kNone});
      s.lower[j][i] = s.upper[j][i];
      if (seam) {
        s.lower[j][i] = static_cast<uint32_t>(s.verts.size());
        s.verts.push_back({theta, phi, kLower});
      }
    }
  for (int j = 0; j + 1 < kRows; ++j)
    for (int i = 0; i < kCols; ++i) {
      uint32_t a = s.lower[j][i], b = s.lower[j][i + 1], c = s.upper[j + 1][i],
               d = s.upper[j + 1][i + 1];
      if (j > 0) s.part.tri.insert(s.part.tri.end(), {a, c, b});
      s.part.tri.insert(s.part.tri.end(), {b, c, d});
    }
  for (int j = 0; j < kRows; ++j) {
    s.part.weld.push_back({s.upper[j][0], s.upper[j][kCols]});
    for (int i = 1; i <= kCols; ++i) s.part.weld.push_back({s.upper[j][0], s.upper[j][i]});
    if (j > 0) s.part.weld.resize(s.part.weld.size() - kCols);  // only the pole is all-welded
  }
  return s;
}

void evalSkin(const Skin& s, const Controls& c, std::vector<vec3>& pos, std::vector<vec4>* col) {
  pos.resize(s.verts.size());
  if (col) col->resize(s.verts.size());
  for (size_t v = 0; v < s.verts.size(); ++v) {
    SkinSample k = skin(s.verts[v].theta, s.verts[v].phi, s.verts[v].side, c);
    pos[v] = k.pos;
    if (col) (*col)[v] = k.color;
  }
}

// Ellipsoid/sphere with its pole on +z and rings at the given polar angles.
void addRings(Part& p, vec3 centre, vec3 radii, const std::vector<float>& alphas,
              const std::vector<vec4>& colours, int segments, bool inward) {
  const uint32_t base = static_cast<uint32_t>(p.pos.size());
  for (size_t r = 0; r < alphas.size(); ++r)
    for (int k = 0; k <= segments; ++k) {
      float b = 2 * kPi * k / segments;
      float a = alphas[r];
      p.pos.push_back(centre + radii * vec3(std::sin(a) * std::cos(b), std::sin(a) * std::sin(b), std::cos(a)));
      p.col.push_back(colours[r]);
    }
  const uint32_t w = segments + 1;
  for (uint32_t r = 0; r + 1 < alphas.size(); ++r) {
    if (alphas[r + 1] == alphas[r]) continue;  // duplicated ring: a hard colour edge
    for (uint32_t k = 0; k < static_cast<uint32_t>(segments); ++k) {
      uint32_t a = base + r * w + k, b = a + 1, c = a + w, d = c + 1;
      if (inward) p.tri.insert(p.tri.end(), {a, b, c, b, d, c});
      else p.tri.insert(p.tri.end(), {a, c, b, b, c, d});
    }
    p.weld.push_back({base + r * w, base + r * w + segments});
  }
}

Part makeEyes() {
  Part p;
  const float iris = std::asin(0.0060f / kEyeR), pupil = std::asin(0.0024f / kEyeR);
  std::vector<float> a;
  std::vector<vec4> c;
  auto ring = [&](float alpha, vec3 colour) { a.push_back(alpha); c.push_back(vec4(colour, 1)); };
  const vec3 pupilC(0.012f, 0.010f, 0.010f), irisIn(0.36f, 0.20f, 0.07f), irisOut(0.09f, 0.16f, 0.13f);
  const vec3 limbus(0.03f, 0.035f, 0.035f), sclera(0.70f, 0.64f, 0.60f);
  ring(0, pupilC);
  ring(pupil * 0.5f, pupilC);
  ring(pupil, pupilC);
  ring(pupil, irisIn);
  for (int k = 1; k <= 6; ++k) {
    float t = k / 6.0f;
    ring(pupil + (iris - pupil) * t * 0.97f, glm::mix(glm::mix(irisIn, irisOut, std::pow(t, 0.7f)), limbus, t > 0.85f ? 0.6f : 0.0f));
  }
  ring(iris, limbus);
  ring(iris, sclera);
  for (int k = 1; k <= 10; ++k) {
    float t = k / 10.0f;
    ring(iris + (kPi - iris) * t, sclera * (1 - 0.25f * smooth01(0.2f, 0.6f, t)) + vec3(0.03f, -0.01f, -0.01f) * t);
  }
  for (float sgn : {-1.0f, 1.0f})
    addRings(p, vec3(sgn * kEyeX, kEyeY, eyeCenterZ()), vec3(kEyeR), a, c, 40, false);
  return p;
}

// Upper (fixed) and lower (jaw) teeth rows: a band with front, bite edge and back.
Part makeTeeth(float frontZ, std::vector<int>& onJaw) {
  Part p;
  for (int row = 0; row < 2; ++row) {
    const bool lower = row == 1;
    const float halfW = lower ? 0.0195f : 0.0215f, depth = 0.020f;
    const float z0 = frontZ - (lower ? 0.0015f : 0.0f);
    const float edgeY = kMouthY + (lower ? -0.0012f : 0.0008f);
    const float rootY = kMouthY + (lower ? -0.011f : 0.012f);
    const int n = 48;
    const uint32_t base = static_cast<uint32_t>(p.pos.size());
    for (int k = 0; k <= n; ++k) {
      float t = -1.15f + 2.3f * k / n;
      float toothU = std::asin(std::sin(t)) * 3.2f;  // tooth index coordinate, wider in front
      float frac = toothU - std::floor(toothU);
      float gap = std::exp(-std::pow(std::min(frac, 1 - frac) / 0.09f, 2.0f));
      vec3 front(halfW * std::sin(t), 0, z0 - depth * (1 - std::cos(t)));
      vec3 inward = glm::normalize(vec3(-std::sin(t) * depth / halfW, 0, -std::cos(t)) * 0.5f + vec3(0, 0, -0.5f));
      float e = edgeY + (lower ? 1.0f : -1.0f) * -0.0007f * gap;
      vec4 tooth(vec3(0.88f, 0.84f, 0.74f) * (1 - 0.45f * gap) * (1 - 0.35f * std::abs(t)), 1);
      vec4 gum(0.55f, 0.20f, 0.20f, 1);
      const float thick = 0.0035f;
      vec3 pts[5] = {front + vec3(0, rootY, 0), front + vec3(0, glm::mix(rootY, e, 0.3f), 0),
                     front + vec3(0, e, 0), front + inward * thick + vec3(0, e, 0),
                     front + inward * thick + vec3(0, rootY, 0)};
      vec4 cols[5] = {gum, tooth, tooth, tooth * 0.8f, tooth * 0.6f};
      cols[3].w = cols[4].w = 1;
      for (int q = 0; q < 5; ++q) {
        p.pos.push_back(pts[q]);
        p.col.push_back(cols[q]);
        onJaw.push_back(lower ? 1 : 0);
      }
    }
    for (uint32_t k = 0; k < static_cast<uint32_t>(n); ++k)
      for (uint32_t q = 0; q < 4; ++q) {
        uint32_t a = base + k * 5 + q, b = a + 1, c = a + 5, d = b + 5;
        // Upper row: the band runs downwards; lower row upwards: flip to face the viewer.
        if (!lower) p.tri.insert(p.tri.end(), {a, b, c, c, b, d});
        else p.tri.insert(p.tri.end(), {a, c, b, c, d, b});
      }
  }
  return p;
}

Part makeMouth(float frontZ, std::vector<float>& jawWeight, std::vector<int>& tongue) {
  Part p;
  std::vector<float> a;
  std::vector<vec4> c;
  for (int k = 0; k <= 14; ++k) {
    a.push_back(kPi * k / 14);
    c.push_back(vec4(glm::mix(vec3(0.30f, 0.07f, 0.07f), vec3(0.05f, 0.012f, 0.012f), k / 14.0f), 1));
  }
  addRings(p, vec3(0, kMouthY - 0.002f, frontZ - 0.024f), vec3(0.024f, 0.016f, 0.022f), a, c, 32, true);
  const size_t bag = p.pos.size();
  for (auto& col : c) col = vec4(0.50f, 0.17f, 0.17f, 1);
  addRings(p, vec3(0, kMouthY - 0.0105f, frontZ - 0.021f), vec3(0.0150f, 0.0045f, 0.017f), a, c, 24, false);
  for (size_t v = 0; v < p.pos.size(); ++v) {
    jawWeight.push_back(v < bag ? smooth01(kMouthY + 0.006f, kMouthY - 0.006f, p.pos[v].y) : 1.0f);
    tongue.push_back(v < bag ? 0 : 1);
  }
  return p;
}

vec3 jawMove(vec3 p, const Controls& c) {
  const vec3 pivot(0, -0.012f, -0.025f);
  vec3 r = glm::rotateX(p - pivot, 0.30f * c("jawOpen")) + pivot;
  return r + vec3(0.006f * (c("jawLeft") - c("jawRight")), 0, 0.006f * c("jawForward"));
}

// Nearest front-facing skin vertex to (x, y) in the frontal projection.
uint32_t nearestFront(const std::vector<vec3>& pos, const std::vector<vec3>& nrm, float x, float y) {
  uint32_t best = 0;
  float bestD = 1e9f;
  for (uint32_t v = 0; v < pos.size(); ++v) {
    if (nrm[v].z < 0.25f || pos[v].z < 0.02f) continue;
    float d = (pos[v].x - x) * (pos[v].x - x) + (pos[v].y - y) * (pos[v].y - y);
    if (d < bestD) bestD = d, best = v;
  }
  return best;
}

// Seam vertex of `row` nearest to x, upper or lower copy.
uint32_t seamVertex(const Skin& s, const std::vector<vec3>& pos, int row, float x, bool upper) {
  uint32_t best = 0;
  float bestD = 1e9f;
  for (int i = 0; i <= s.cols; ++i) {
    uint32_t v = upper ? s.upper[row][i] : s.lower[row][i];
    if (pos[v].z < 0.02f) continue;
    float d = std::abs(pos[v].x - x);
    if (d < bestD) bestD = d, best = v;
  }
  return best;
}

std::array<uint32_t, 68> findLandmarks(const Skin& s, const std::vector<vec3>& pos,
                                       const std::vector<vec3>& nrm) {
  std::array<uint32_t, 68> lm{};
  // Jaw contour 0..16: outermost front-facing vertex in each direction from the face centre.
  const float cx = 0, cy = -0.030f;
  for (int k = 0; k < 17; ++k) {
    float a = kPi * (1.0f + k / 16.0f) - (k < 8 ? 0.12f : k > 8 ? -0.12f : 0) * (1 - std::abs(k - 8) / 8.0f);
    a = kPi * 1.04f + (kPi * 0.92f) * k / 16.0f;
    float best = -1;
    for (uint32_t v = 0; v < pos.size(); ++v) {
      if (nrm[v].z < 0.15f || pos[v].z < 0.0f) continue;
      float dx = pos[v].x - cx, dy = pos[v].y - cy;
      float r = std::sqrt(dx * dx + dy * dy);
      float ang = std::atan2(dy, dx);
      if (ang < 0) ang += 2 * kPi;
      if (std::abs(ang - a) < 0.03f && r > best) best = r, lm[k] = v;
    }
  }
  // Brows 17..21 (right, outer to inner), 22..26 (left, inner to outer).
  for (int k = 0; k < 5; ++k) {
    float bx = 1 - k * 0.5f;
    lm[17 + k] = nearestFront(pos, nrm, -(kEyeX + 0.021f * bx), browY(bx));
    lm[26 - k] = nearestFront(pos, nrm, kEyeX + 0.021f * bx, browY(bx));
  }
  const float noseY[4] = {0.002f, -0.009f, -0.020f, -0.031f};
  for (int k = 0; k < 4; ++k) lm[27 + k] = nearestFront(pos, nrm, 0, noseY[k]);
  const float nx[5] = {-0.014f, -0.007f, 0, 0.007f, 0.014f}, ny[5] = {-0.039f, -0.042f, -0.044f, -0.042f, -0.039f};
  for (int k = 0; k < 5; ++k) lm[31 + k] = nearestFront(pos, nrm, nx[k], ny[k]);
  // Eyes: the lid seams. Corners at ex = -1.08 (inner) and 0.92 (outer).
  auto eye = [&](float sgn, float ex, bool upper) {
    return seamVertex(s, pos, s.eyeRow, sgn * (kEyeX + kEyeW * ex), upper);
  };
  const float outerC = 0.92f, innerC = -1.08f, t1 = 0.92f - 2.0f / 3, t2 = 0.92f - 4.0f / 3;
  lm[36] = eye(-1, outerC, true); lm[37] = eye(-1, t1, true); lm[38] = eye(-1, t2, true);
  lm[39] = eye(-1, innerC, true); lm[40] = eye(-1, t2, false); lm[41] = eye(-1, t1, false);
  lm[42] = eye(1, innerC, true); lm[43] = eye(1, t2, true); lm[44] = eye(1, t1, true);
  lm[45] = eye(1, outerC, true); lm[46] = eye(1, t1, false); lm[47] = eye(1, t2, false);
  // Lips: outer outline 48..59, inner (the seam) 60..67.
  lm[48] = seamVertex(s, pos, s.mouthRow, -kMouthW, true);
  lm[54] = seamVertex(s, pos, s.mouthRow, kMouthW, true);
  const float ux[5] = {-0.017f, -0.008f, 0, 0.008f, 0.017f};
  for (int k = 0; k < 5; ++k) {
    lm[49 + k] = nearestFront(pos, nrm, ux[k], kMouthY + upperLipHeight(ux[k]));
    lm[55 + k] = nearestFront(pos, nrm, -ux[k], kMouthY - lowerLipHeight(ux[k]));
  }
  lm[60] = seamVertex(s, pos, s.mouthRow, -(kMouthW - 0.0035f), true);
  lm[64] = seamVertex(s, pos, s.mouthRow, kMouthW - 0.0035f, true);
  const float ix[3] = {-0.010f, 0, 0.010f};
  for (int k = 0; k < 3; ++k) {
    lm[61 + k] = seamVertex(s, pos, s.mouthRow, ix[k], true);
    lm[65 + k] = seamVertex(s, pos, s.mouthRow, -ix[k], false);
  }
  return lm;
}

std::vector<float> flat(const std::vector<vec3>& v) {
  std::vector<float> out;
  out.reserve(v.size() * 3);
  for (auto& p : v) out.insert(out.end(), {p.x, p.y, p.z});
  return out;
}

std::vector<float> delta(const std::vector<vec3>& a, const std::vector<vec3>& b) {
  std::vector<float> out;
  out.reserve(a.size() * 3);
  for (size_t i = 0; i < a.size(); ++i) {
    vec3 d = a[i] - b[i];
    out.insert(out.end(), {d.x, d.y, d.z});
  }
  return out;
}

}  // namespace

DefaultHead buildDefaultHead() {
  DefaultHead head;
  const Controls neutral;
  Skin skinTopo = makeSkinTopology();
  std::vector<vec3> p0;
  std::vector<vec4> col;
  evalSkin(skinTopo, neutral, p0, &col);
  const std::vector<vec3> n0 = normalsOf(skinTopo.part, p0);
  head.landmarks = findLandmarks(skinTopo, p0, n0);
  // Teeth and mouth sit behind the lips' front.
  const float lipZ = p0[skinTopo.upper[skinTopo.mouthRow][skinTopo.cols / 2]].z;

  std::vector<int> teethOnJaw, tongue;
  std::vector<float> mouthJaw;
  Part eyes = makeEyes(), teeth = makeTeeth(lipZ - 0.0065f, teethOnJaw),
       mouth = makeMouth(lipZ, mouthJaw, tongue);

  // Shape of every part for a set of controls.
  auto shapes = [&](const Controls& c) {
    std::vector<std::vector<vec3>> out(4);
    evalSkin(skinTopo, c, out[0], nullptr);
    out[1] = eyes.pos;
    const size_t half = eyes.pos.size() / 2;
    for (size_t v = 0; v < eyes.pos.size(); ++v) {
      const bool left = v >= half;
      const vec3 centre(left ? kEyeX : -kEyeX, kEyeY, eyeCenterZ());
      const char* side = left ? "Left" : "Right";
      auto w = [&](const char* base) { return c((std::string(base) + side).c_str()); };
      const float inSign = left ? -1.0f : 1.0f;  // looking "in" turns towards the nose
      vec3 q = eyes.pos[v] - centre;
      q = glm::rotateY(q, 0.38f * inSign * (w("eyeLookIn") - w("eyeLookOut")));
      q = glm::rotateX(q, 0.32f * (w("eyeLookDown") - w("eyeLookUp")));
      out[1][v] = centre + q;
    }
    out[2] = teeth.pos;
    for (size_t v = 0; v < teeth.pos.size(); ++v)
      if (teethOnJaw[v]) out[2][v] = jawMove(teeth.pos[v], c);
    out[3] = mouth.pos;
    for (size_t v = 0; v < mouth.pos.size(); ++v) {
      vec3 q = mouth.pos[v];
      if (tongue[v]) q += vec3(0, -0.002f, 0.016f) * c("tongueOut");
      out[3][v] = glm::mix(q, jawMove(q, c), mouthJaw[v]);
    }
    return out;
  };
  const Part* parts[4] = {&skinTopo.part, &eyes, &teeth, &mouth};
  const char* names[4] = {"skin", "eyes", "teeth", "mouth"};
  const float rough[4] = {0.55f, 0.12f, 0.35f, 0.8f};
  auto base = shapes(neutral);
  base[0] = p0;
  std::vector<std::vector<vec3>> baseN(4);
  for (int k = 0; k < 4; ++k) {
    baseN[k] = normalsOf(*parts[k], base[k]);
    GeneratedPrimitive g;
    g.name = names[k];
    g.roughness = rough[k];
    g.positions = flat(base[k]);
    g.normals = flat(baseN[k]);
    const auto& cols = k == 0 ? col : parts[k]->col;
    for (auto& c : cols) g.colors.insert(g.colors.end(), {c.r, c.g, c.b, c.a});
    g.indices = parts[k]->tri;
    head.primitives.push_back(std::move(g));
  }
  for (size_t t = 0; t < kArkitNames.size(); ++t) {
    Controls c;
    c.w[t] = 1;
    auto s = shapes(c);
    for (int k = 0; k < 4; ++k) {
      head.primitives[k].targetPositions.push_back(delta(s[k], base[k]));
      head.primitives[k].targetNormals.push_back(delta(normalsOf(*parts[k], s[k]), baseN[k]));
    }
  }
  return head;
}

AvatarModel toAvatarModel(const DefaultHead& head) {
  AvatarModel m;
  m.sourcePath = "(generated default head)";
  for (auto n : kArkitNames) m.channels.push_back({std::string(n), std::string(n)});
  Mesh mesh;
  mesh.name = "DefaultHead";
  for (size_t k = 0; k < head.primitives.size(); ++k) {
    const auto& g = head.primitives[k];
    Material mat;
    mat.name = g.name;
    mat.roughness = g.roughness;
    m.materials.push_back(mat);
    Primitive p;
    p.material = static_cast<int>(k);
    p.positions = g.positions;
    p.normals = g.normals;
    p.colors = g.colors;
    p.indices = g.indices;
    for (size_t t = 0; t < g.targetPositions.size(); ++t)
      p.targets.push_back({static_cast<int>(t), g.targetPositions[t], g.targetNormals[t]});
    mesh.primitives.push_back(std::move(p));
  }
  m.meshes.push_back(std::move(mesh));
  Node node;
  node.name = "Head";
  node.mesh = 0;
  m.nodes.push_back(node);
  m.rootNodes = {0};
  for (uint32_t v : head.landmarks) m.landmarks.push_back({0, 0, v});
  return m;
}

}  // namespace mimic::avatar
