#include "render/gl/avatar_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <numeric>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "render/gl/avatar_shaders.h"
#include "render/gl/cpu_morph.h"
#include "render/gl/gl_library.h"

namespace mimic::render {

struct AvatarRenderer::Impl {
  struct Draw {
    GLuint vao = 0, buffers[5] = {}, deltaBuffer = 0, deltaTexture = 0;
    GLsizei indexCount = 0;
    int vertexCount = 0;
    std::vector<int> targetChannels;  // channel of each local target
    int material = -1;
    glm::mat4 world{1};
    std::unique_ptr<PrimitiveMorpher> morpher;  // CPU path: buffers[0] = interleaved pos+normal
  };
  std::vector<Draw> draws;
  std::vector<avatar::Material> materials;
  std::vector<GLuint> textures;
  GLuint program = 0, backgroundProgram = 0, emptyVao = 0;
  // drawFbo has the colour and depth buffers (multisampled when samples > 1, then resolved into
  // resolveFbo, colour and depth; without MSAA, resolveFbo is 0 and images are read from drawFbo).
  GLuint drawFbo = 0, drawColor = 0, drawDepth = 0, resolveFbo = 0, resolveColor = 0,
         resolveDepth = 0;
  RenderOptions options;
  bool cpuMorph = false;
  int samples = 1;
  std::string rendererName;
  std::vector<float> blended;  // CPU path scratch: one primitive's interleaved vertices
  glm::vec3 centre{0}, pivot{0};
  float radius = 1;
  glm::mat4 view{1}, proj{1}, headMatrix{1};
  cv::Mat flipped;

  void makeFramebuffers(cv::Size size);
  void freeFramebuffers();
};

namespace {

GLint uniform(GLuint program, const char* name) { return glGetUniformLocation(program, name); }

glm::mat4 toGlm(const avatar::Mat4& m) { return glm::make_mat4(m.data()); }

avatar::Material defaultMaterial() {
  avatar::Material m;
  m.baseColor = {0.7f, 0.7f, 0.7f, 1};
  return m;
}

}  // namespace

void AvatarRenderer::Impl::makeFramebuffers(cv::Size size) {
  // samples == 1: plain renderbuffers (storage with 0 samples), no resolve blit.
  const GLsizei storageSamples = samples > 1 ? samples : 0;
  glGenFramebuffers(1, &drawFbo);
  glGenRenderbuffers(1, &drawColor);
  glGenRenderbuffers(1, &drawDepth);
  glBindRenderbuffer(GL_RENDERBUFFER, drawColor);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, storageSamples, GL_RGBA8, size.width,
                                   size.height);
  glBindRenderbuffer(GL_RENDERBUFFER, drawDepth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, storageSamples, GL_DEPTH_COMPONENT24,
                                   size.width, size.height);
  glBindFramebuffer(GL_FRAMEBUFFER, drawFbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, drawColor);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, drawDepth);
  if (samples <= 1) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return;
  }
  glGenFramebuffers(1, &resolveFbo);
  glGenRenderbuffers(1, &resolveColor);
  glBindRenderbuffer(GL_RENDERBUFFER, resolveColor);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, size.width, size.height);
  glBindFramebuffer(GL_FRAMEBUFFER, resolveFbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolveColor);
  // Same format as drawDepth, so readDepth() can blit it (depth blits need matching formats).
  glGenRenderbuffers(1, &resolveDepth);
  glBindRenderbuffer(GL_RENDERBUFFER, resolveDepth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size.width, size.height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, resolveDepth);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void AvatarRenderer::Impl::freeFramebuffers() {
  glDeleteFramebuffers(1, &drawFbo);
  glDeleteFramebuffers(1, &resolveFbo);  // 0 is silently ignored
  glDeleteRenderbuffers(1, &drawColor);
  glDeleteRenderbuffers(1, &drawDepth);
  glDeleteRenderbuffers(1, &resolveColor);
  glDeleteRenderbuffers(1, &resolveDepth);
  drawFbo = drawColor = drawDepth = resolveFbo = resolveColor = resolveDepth = 0;
}

bool isSoftwareRenderer() {
  const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  if (!name) return false;
  for (const char* software : {"llvmpipe", "softpipe", "swrast"})
    if (std::strstr(name, software)) return true;
  return false;
}

AvatarRenderer::AvatarRenderer(std::unique_ptr<Impl> impl, cv::Size size)
    : impl_(std::move(impl)), size_(size) {}

AvatarRenderer::~AvatarRenderer() {
  for (auto& d : impl_->draws) {
    glDeleteVertexArrays(1, &d.vao);
    glDeleteBuffers(5, d.buffers);
    glDeleteBuffers(1, &d.deltaBuffer);
    glDeleteTextures(1, &d.deltaTexture);
  }
  glDeleteTextures(static_cast<GLsizei>(impl_->textures.size()), impl_->textures.data());
  glDeleteProgram(impl_->program);
  glDeleteProgram(impl_->backgroundProgram);
  glDeleteVertexArrays(1, &impl_->emptyVao);
  impl_->freeFramebuffers();
}

core::Result<std::unique_ptr<AvatarRenderer>> AvatarRenderer::create(
    const avatar::AvatarModel& model, cv::Size size, const RenderOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  auto program = linkProgram(kAvatarVertexShader, kAvatarFragmentShader, "avatar shader");
  if (!program) return std::unexpected(program.error());
  impl->program = *program;
  auto background = linkProgram(kBackgroundVertexShader, kBackgroundFragmentShader, "avatar background shader");
  if (!background) return std::unexpected(background.error());
  impl->backgroundProgram = *background;
  glGenVertexArrays(1, &impl->emptyVao);
  impl->materials = model.materials;
  const auto* rendererName = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  impl->rendererName = rendererName ? rendererName : "unknown renderer";
  const bool software = isSoftwareRenderer();
  impl->cpuMorph = options.morph == MorphPath::kCpu || (options.morph == MorphPath::kAuto && software);
  GLint maxSamples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  const int wanted = options.msaaSamples == RenderOptions::kAutoSamples ? (software ? 1 : 4)
                                                                        : options.msaaSamples;
  impl->samples = std::clamp(wanted, 1, std::max(1, static_cast<int>(maxSamples)));

  for (const auto& t : model.textures) {
    GLuint tex = 0;
    if (!t.rgba.empty()) {
      glGenTextures(1, &tex);
      glBindTexture(GL_TEXTURE_2D, tex);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, t.width, t.height, 0, GL_RGBA,
                   GL_UNSIGNED_BYTE, t.rgba.data());
      glGenerateMipmap(GL_TEXTURE_2D);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    }
    impl->textures.push_back(tex);
  }

  GLint maxTexels = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &maxTexels);
  for (const auto& node : model.nodes) {
    if (node.mesh < 0) continue;
    const auto& mesh = model.meshes[node.mesh];
    for (const auto& p : mesh.primitives) {
      Impl::Draw d;
      d.world = toGlm(node.world);
      d.material = p.material;
      d.vertexCount = static_cast<int>(p.vertexCount());
      d.indexCount = static_cast<GLsizei>(p.indices.size());
      glGenVertexArrays(1, &d.vao);
      glBindVertexArray(d.vao);
      glGenBuffers(5, d.buffers);
      auto attribute = [&](int slot, const std::vector<float>& data, int components,
                           std::array<float, 4> fallback) {
        if (data.empty()) {
          glDisableVertexAttribArray(slot);
          glVertexAttrib4fv(slot, fallback.data());
          return;
        }
        glBindBuffer(GL_ARRAY_BUFFER, d.buffers[slot]);
        glBufferData(GL_ARRAY_BUFFER, data.size() * sizeof(float), data.data(), GL_STATIC_DRAW);
        glEnableVertexAttribArray(slot);
        glVertexAttribPointer(slot, components, GL_FLOAT, GL_FALSE, 0, nullptr);
      };
      if (impl->cpuMorph && !p.targets.empty()) {
        // Positions and normals interleaved in one dynamic buffer, rewritten by render().
        d.morpher = std::make_unique<PrimitiveMorpher>(p);
        const std::vector<float>& rest = d.morpher->rest();
        glBindBuffer(GL_ARRAY_BUFFER, d.buffers[0]);
        glBufferData(GL_ARRAY_BUFFER, rest.size() * sizeof(float), rest.data(), GL_DYNAMIC_DRAW);
        for (int slot : {0, 1}) {
          glEnableVertexAttribArray(slot);
          glVertexAttribPointer(slot, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                                reinterpret_cast<const void*>(slot * 3 * sizeof(float)));
        }
      } else {
        attribute(0, p.positions, 3, {0, 0, 0, 1});
        attribute(1, p.normals, 3, {0, 0, 1, 0});
      }
      attribute(2, p.uvs, 2, {0, 0, 0, 0});
      attribute(3, p.colors, 4, {1, 1, 1, 1});
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.buffers[4]);
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, p.indices.size() * sizeof(uint32_t), p.indices.data(),
                   GL_STATIC_DRAW);
      glBindVertexArray(0);
      if (!p.targets.empty() && !d.morpher) {
        const size_t texels = p.targets.size() * 2 * p.vertexCount();
        if (texels > static_cast<size_t>(maxTexels))
          return core::fail(model.sourcePath + ": mesh " + mesh.name + " has " +
                            std::to_string(texels) + " morph texels, over this GPU's limit of " +
                            std::to_string(maxTexels));
        std::vector<float> deltas(texels * 3, 0.0f);
        for (size_t t = 0; t < p.targets.size(); ++t) {
          const auto& target = p.targets[t];
          std::copy(target.positionDelta.begin(), target.positionDelta.end(),
                    deltas.begin() + (2 * t) * p.vertexCount() * 3);
          std::copy(target.normalDelta.begin(), target.normalDelta.end(),
                    deltas.begin() + (2 * t + 1) * p.vertexCount() * 3);
          d.targetChannels.push_back(target.channel);
        }
        glGenBuffers(1, &d.deltaBuffer);
        glBindBuffer(GL_TEXTURE_BUFFER, d.deltaBuffer);
        glBufferData(GL_TEXTURE_BUFFER, deltas.size() * sizeof(float), deltas.data(),
                     GL_STATIC_DRAW);
        glGenTextures(1, &d.deltaTexture);
        glBindTexture(GL_TEXTURE_BUFFER, d.deltaTexture);
        glTexBuffer(GL_TEXTURE_BUFFER, GL_RGB32F, d.deltaBuffer);
        glBindBuffer(GL_TEXTURE_BUFFER, 0);
      }
      impl->draws.push_back(std::move(d));
    }
  }

  const avatar::Bounds b =
      options.framing == Framing::kFace ? model.morphedMeshBounds() : model.bounds();
  const glm::vec3 lo(b.min[0], b.min[1], b.min[2]), hi(b.max[0], b.max[1], b.max[2]);
  impl->centre = (lo + hi) * 0.5f;
  impl->radius = std::max(hi.y - lo.y, hi.x - lo.x) * 0.5f * options.margin;
  // The head turns about a point low in the head, towards the back (roughly the top of the neck).
  impl->pivot = glm::vec3(impl->centre.x, lo.y + 0.3f * (hi.y - lo.y), impl->centre.z - 0.15f * (hi.z - lo.z));
  impl->makeFramebuffers(size);
  for (GLuint fbo : {impl->drawFbo, impl->resolveFbo}) {
    if (fbo == 0) continue;
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      return core::fail("offscreen framebuffer incomplete (status " + std::to_string(status) + ")");
  }
  return std::unique_ptr<AvatarRenderer>(new AvatarRenderer(std::move(impl), size));
}

void AvatarRenderer::resize(cv::Size size) {
  if (size == size_) return;
  impl_->freeFramebuffers();
  impl_->makeFramebuffers(size);
  size_ = size;
}

std::string AvatarRenderer::describe() const {
  return std::string(impl_->cpuMorph ? "morphs on the CPU" : "morphs on the GPU") + ", " +
         (impl_->samples > 1 ? std::to_string(impl_->samples) + "x MSAA" : "no MSAA") + " (" +
         impl_->rendererName + ")";
}

cv::Mat AvatarRenderer::render(std::span<const float> weights, const HeadRotation& head) {
  cv::Mat out;
  render(weights, head, out);
  return out;
}

void AvatarRenderer::render(std::span<const float> weights, const HeadRotation& head,
                            cv::Mat& bgr) {
  Impl& m = *impl_;
  const float aspect = static_cast<float>(size_.width) / size_.height;
  const float fovY = glm::radians(m.options.fovYDeg);
  const float fit = m.radius / std::tan(fovY / 2) / std::min(1.0f, aspect);
  const glm::vec3 eye = m.centre + glm::vec3(0, 0, fit + m.radius);
  m.view = glm::lookAt(eye, m.centre, glm::vec3(0, 1, 0));
  m.proj = glm::perspective(fovY, aspect, std::max(fit * 0.2f, 1e-3f), fit + 4 * m.radius);
  glm::mat4 r(1);
  // AvatarPose carries degrees (its units, and the trace's); GLM takes radians.
  r = glm::rotate(r, glm::radians(head.yawDeg), glm::vec3(0, 1, 0));
  r = glm::rotate(r, glm::radians(head.pitchDeg), glm::vec3(1, 0, 0));
  r = glm::rotate(r, glm::radians(head.rollDeg), glm::vec3(0, 0, 1));
  m.headMatrix = glm::translate(glm::mat4(1), m.pivot) * r * glm::translate(glm::mat4(1), -m.pivot);

  glBindFramebuffer(GL_FRAMEBUFFER, m.drawFbo);
  glViewport(0, 0, size_.width, size_.height);
  glDisable(GL_BLEND);
  glClearColor(0.1f, 0.1f, 0.12f, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (m.options.backgroundGradient) {
    glDisable(GL_DEPTH_TEST);
    glUseProgram(m.backgroundProgram);
    glBindVertexArray(m.emptyVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glUseProgram(m.program);
  glUniformMatrix4fv(uniform(m.program, "uView"), 1, GL_FALSE, glm::value_ptr(m.view));
  glUniformMatrix4fv(uniform(m.program, "uProj"), 1, GL_FALSE, glm::value_ptr(m.proj));
  glUniform3fv(uniform(m.program, "uEye"), 1, glm::value_ptr(eye));
  glUniform1i(uniform(m.program, "uDeltas"), 0);
  glUniform1i(uniform(m.program, "uBaseTexture"), 1);

  std::vector<std::pair<float, int>> active;
  glm::vec4 ids[kMaxActiveTargets / 4], ws[kMaxActiveTargets / 4];
  for (int pass = 0; pass < 2; ++pass) {  // opaque and masked first, then blended
    for (const auto& d : m.draws) {
      const avatar::Material mat =
          d.material >= 0 ? m.materials[d.material] : defaultMaterial();
      if ((mat.alphaMode == avatar::AlphaMode::kBlend) != (pass == 1)) continue;
      if (pass == 1) {
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
      }
      active.clear();
      if (d.morpher && d.morpher->blend(weights, m.blended)) {
        glBindBuffer(GL_ARRAY_BUFFER, d.buffers[0]);
        glBufferSubData(GL_ARRAY_BUFFER, 0, m.blended.size() * sizeof(float), m.blended.data());
      }
      for (size_t t = 0; t < d.targetChannels.size(); ++t) {  // empty on the CPU path
        const int c = d.targetChannels[t];
        const float w = c >= 0 && c < static_cast<int>(weights.size()) ? weights[c] : 0.0f;
        if (w != 0.0f) active.push_back({w, static_cast<int>(t)});
      }
      if (active.size() > kMaxActiveTargets) {
        std::partial_sort(active.begin(), active.begin() + kMaxActiveTargets, active.end(),
                          [](auto a, auto b) { return std::abs(a.first) > std::abs(b.first); });
        active.resize(kMaxActiveTargets);
      }
      for (size_t i = 0; i < active.size(); ++i) {
        ids[i / 4][i % 4] = static_cast<float>(active[i].second);
        ws[i / 4][i % 4] = active[i].first;
      }
      glUniform1i(uniform(m.program, "uActiveCount"), static_cast<int>(active.size()));
      if (!active.empty()) {
        glUniform4fv(uniform(m.program, "uActiveIds"), kMaxActiveTargets / 4, glm::value_ptr(ids[0]));
        glUniform4fv(uniform(m.program, "uActiveWeights"), kMaxActiveTargets / 4, glm::value_ptr(ws[0]));
      }
      glUniform1i(uniform(m.program, "uVertexCount"), d.vertexCount);
      const glm::mat4 model = m.headMatrix * d.world;
      glUniformMatrix4fv(uniform(m.program, "uModel"), 1, GL_FALSE, glm::value_ptr(model));
      const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(model)));
      glUniformMatrix3fv(uniform(m.program, "uNormalMatrix"), 1, GL_FALSE, glm::value_ptr(normalMatrix));
      glUniform4fv(uniform(m.program, "uBaseColor"), 1, mat.baseColor.data());
      glUniform1f(uniform(m.program, "uRoughness"), mat.roughness);
      glUniform1f(uniform(m.program, "uMetallic"), mat.metallic);
      glUniform1f(uniform(m.program, "uAlphaCutoff"),
                  mat.alphaMode == avatar::AlphaMode::kMask ? mat.alphaCutoff : -1.0f);
      const GLuint tex = mat.baseColorTexture >= 0 ? m.textures[mat.baseColorTexture] : 0;
      glUniform1i(uniform(m.program, "uHasTexture"), tex != 0);
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_2D, tex);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_BUFFER, d.deltaTexture);
      if (mat.doubleSided) glDisable(GL_CULL_FACE);
      else glEnable(GL_CULL_FACE);
      glBindVertexArray(d.vao);
      glDrawElements(GL_TRIANGLES, d.indexCount, GL_UNSIGNED_INT, nullptr);
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glBindVertexArray(0);
  if (m.resolveFbo != 0) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.drawFbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.resolveFbo);
    glBlitFramebuffer(0, 0, size_.width, size_.height, 0, 0, size_.width, size_.height,
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.resolveFbo != 0 ? m.resolveFbo : m.drawFbo);
  m.flipped.create(size_, CV_8UC3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, size_.width, size_.height, GL_BGR, GL_UNSIGNED_BYTE, m.flipped.data);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  cv::flip(m.flipped, bgr, 0);  // GL's first row is the bottom one
}

std::array<float, 2> AvatarRenderer::project(const std::array<float, 3>& world) const {
  const glm::vec4 clip = impl_->proj * impl_->view * impl_->headMatrix *
                         glm::vec4(world[0], world[1], world[2], 1);
  return {(clip.x / clip.w * 0.5f + 0.5f) * size_.width,
          (1 - (clip.y / clip.w * 0.5f + 0.5f)) * size_.height};
}

cv::Mat AvatarRenderer::readDepth() {
  Impl& m = *impl_;
  if (m.resolveFbo != 0) {  // multisampled depth cannot be read: resolve it first
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.drawFbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.resolveFbo);
    glBlitFramebuffer(0, 0, size_.width, size_.height, 0, 0, size_.width, size_.height,
                      GL_DEPTH_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.resolveFbo != 0 ? m.resolveFbo : m.drawFbo);
  cv::Mat flipped(size_, CV_32FC1), depth;
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, size_.width, size_.height, GL_DEPTH_COMPONENT, GL_FLOAT, flipped.data);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  cv::flip(flipped, depth, 0);
  return depth;
}

std::array<float, 3> AvatarRenderer::unproject(float x, float y, float depth) const {
  const glm::vec4 ndc(x / size_.width * 2 - 1, (1 - y / size_.height) * 2 - 1, depth * 2 - 1, 1);
  const glm::vec4 p = glm::inverse(impl_->proj * impl_->view * impl_->headMatrix) * ndc;
  return {p.x / p.w, p.y / p.w, p.z / p.w};
}

}  // namespace mimic::render
