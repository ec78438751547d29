#include "render/gl/avatar_shaders.h"

namespace mimic::render {

const char* const kAvatarVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
layout(location = 3) in vec4 aColor;
uniform mat4 uModel, uView, uProj;
uniform mat3 uNormalMatrix;
uniform samplerBuffer uDeltas;   // (2 * target + {0 position, 1 normal}) * uVertexCount + vertex
uniform int uVertexCount;
uniform int uActiveCount;
uniform vec4 uActiveIds[16];     // 64 target indices, 4 per vec4
uniform vec4 uActiveWeights[16];
out vec3 vWorld;
out vec3 vNormal;
out vec2 vUv;
out vec4 vColor;
void main() {
  vec3 p = aPosition, n = aNormal;
  for (int i = 0; i < uActiveCount; ++i) {
    int t = int(uActiveIds[i / 4][i % 4] + 0.5);
    float w = uActiveWeights[i / 4][i % 4];
    p += w * texelFetch(uDeltas, (2 * t) * uVertexCount + gl_VertexID).xyz;
    n += w * texelFetch(uDeltas, (2 * t + 1) * uVertexCount + gl_VertexID).xyz;
  }
  vec4 world = uModel * vec4(p, 1.0);
  vWorld = world.xyz;
  vNormal = uNormalMatrix * n;
  vUv = aUv;
  vColor = aColor;
  gl_Position = uProj * uView * world;
})";

// Linear-space shading tuned for skin: see avatar_renderer.h for the light rig.
const char* const kAvatarFragmentShader = R"(#version 330 core
in vec3 vWorld;
in vec3 vNormal;
in vec2 vUv;
in vec4 vColor;
uniform vec3 uEye;
uniform vec4 uBaseColor;
uniform bool uHasTexture;
uniform sampler2D uBaseTexture;
uniform float uRoughness, uMetallic, uAlphaCutoff;
out vec4 fragColor;

vec3 filmic(vec3 x) {  // Narkowicz's ACES fit
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

vec3 specular(vec3 n, vec3 v, vec3 l, vec3 f0, float rough) {
  vec3 h = normalize(l + v);
  float s = clamp(2.0 / max(rough * rough * rough * rough, 1e-3) - 2.0, 2.0, 2048.0);
  float nh = max(dot(n, h), 0.0);
  vec3 fresnel = f0 + (1.0 - f0) * pow(1.0 - max(dot(h, v), 0.0), 5.0);
  return fresnel * (s + 8.0) / 25.13 * pow(nh, s) * max(dot(n, l), 0.0);
}

void main() {
  vec4 albedo = uBaseColor * vColor;
  if (uHasTexture) albedo *= texture(uBaseTexture, vUv);
  if (uAlphaCutoff >= 0.0 && albedo.a < uAlphaCutoff) discard;
  vec3 n = normalize(vNormal);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(uEye - vWorld);
  float rough = clamp(uRoughness, 0.08, 1.0);
  vec3 diffuseColor = albedo.rgb * (1.0 - uMetallic);
  vec3 f0 = mix(vec3(0.035), albedo.rgb, uMetallic);

  vec3 keyDir = normalize(vec3(-0.65, 0.55, 0.55));
  vec3 keyColor = vec3(1.0, 0.93, 0.85) * 2.2;
  vec3 fillDir = normalize(vec3(0.75, 0.05, 0.55));
  vec3 fillColor = vec3(0.55, 0.62, 0.78) * 0.45;
  vec3 rimDir = normalize(vec3(0.3, 0.5, -0.8));

  // Wrapped diffuse with a warm terminator: light that "bleeds" past the shadow line.
  float nk = dot(n, keyDir);
  float wrap = max((nk + 0.4) / 1.4, 0.0);
  float lambert = max(nk, 0.0);
  vec3 scatter = vec3(0.55, 0.18, 0.10) * (wrap - lambert) * 0.9;
  vec3 colour = diffuseColor * keyColor * (lambert + scatter);
  colour += diffuseColor * fillColor * max((dot(n, fillDir) + 0.2) / 1.2, 0.0);
  // Hemispheric ambient: sky above, warm bounce below.
  vec3 sky = vec3(0.42, 0.47, 0.56), ground = vec3(0.30, 0.24, 0.20);
  colour += diffuseColor * mix(ground, sky, n.y * 0.5 + 0.5) * 0.40;
  colour += specular(n, v, keyDir, f0, rough) * keyColor;
  colour += specular(n, v, fillDir, f0, rough) * fillColor * 0.5;
  // Rim: Fresnel-weighted back light outlining the silhouette.
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * (0.35 + 0.65 * max(dot(n, rimDir) + 0.3, 0.0));
  colour += vec3(0.55, 0.65, 0.85) * rim * 0.45 * (0.4 + 0.6 * diffuseColor);
  fragColor = vec4(pow(filmic(colour * 0.75), vec3(1.0 / 2.2)), albedo.a);
})";

const char* const kBackgroundVertexShader = R"(#version 330 core
out vec2 vPos;
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  vPos = p;
  gl_Position = vec4(p, 0.999, 1.0);
})";

const char* const kBackgroundFragmentShader = R"(#version 330 core
in vec2 vPos;
out vec4 fragColor;
void main() {
  vec3 top = vec3(0.20, 0.23, 0.28), bottom = vec3(0.07, 0.075, 0.09);
  float vignette = 1.0 - 0.25 * dot(vPos * 0.7, vPos * 0.7);
  fragColor = vec4(mix(bottom, top, vPos.y * 0.5 + 0.5) * vignette, 1.0);
})";

}  // namespace mimic::render
