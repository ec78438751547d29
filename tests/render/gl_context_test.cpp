// The offscreen GL context without a display: EGL on Mesa's surfaceless platform renders into a
// framebuffer object, the automatic choice takes it when DISPLAY is unset, and contexts share
// the EGL display (destroying one leaves the other working).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <optional>
#include <string>

#include "render/gl/gl_context.h"

namespace mimic::render {
namespace {

// Unsets an environment variable for the scope, restoring it afterwards.
class ScopedUnset {
 public:
  explicit ScopedUnset(const char* name) : name_(name) {
    if (const char* v = std::getenv(name)) saved_ = v;
    ::unsetenv(name);
  }
  ~ScopedUnset() {
    if (saved_) ::setenv(name_, saved_->c_str(), 1);
  }

 private:
  const char* name_;
  std::optional<std::string> saved_;
};

// Clears a 4x4 framebuffer object to `rgb` (0..255) and reads back its pixel (1, 2).
std::array<int, 3> clearAndRead(std::array<int, 3> rgb) {
  GLuint fbo = 0, colour = 0;
  glGenFramebuffers(1, &fbo);
  glGenRenderbuffers(1, &colour);
  glBindRenderbuffer(GL_RENDERBUFFER, colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 4, 4);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
  EXPECT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER), static_cast<GLenum>(GL_FRAMEBUFFER_COMPLETE));
  glViewport(0, 0, 4, 4);
  glClearColor(rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  unsigned char pixel[4] = {0, 0, 0, 0};
  glReadPixels(1, 2, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteRenderbuffers(1, &colour);
  glDeleteFramebuffers(1, &fbo);
  return {pixel[0], pixel[1], pixel[2]};
}

TEST(GlContext, EglRendersIntoAFramebufferWithoutADisplay) {
  ScopedUnset display("DISPLAY"), wayland("WAYLAND_DISPLAY");
  auto context = GlContext::createHidden(GlBackend::kEgl);
  ASSERT_TRUE(context) << context.error().message;
  EXPECT_EQ((*context)->backend(), GlBackend::kEgl);
  EXPECT_EQ((*context)->backendName().rfind("EGL", 0), 0u) << (*context)->backendName();
  // A 3.3+ core context: the renderers' shaders are "#version 330 core".
  const std::string version = (*context)->version();
  ASSERT_FALSE(version.empty());
  EXPECT_GE(std::stod(version), 3.3) << version;
  EXPECT_NE(version.find("Core Profile"), std::string::npos) << version;
  EXPECT_FALSE((*context)->renderer().empty());
  const auto pixel = clearAndRead({64, 128, 192});
  EXPECT_EQ(pixel, (std::array<int, 3>{64, 128, 192}));
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST(GlContext, AutomaticChoiceIsEglWithoutADisplay) {
  ScopedUnset display("DISPLAY"), wayland("WAYLAND_DISPLAY"), forced("MIMIC_GL");
  auto context = GlContext::createHidden();
  ASSERT_TRUE(context) << context.error().message;
  EXPECT_EQ((*context)->backend(), GlBackend::kEgl) << (*context)->backendName();
  EXPECT_EQ(clearAndRead({10, 200, 30}), (std::array<int, 3>{10, 200, 30}));
}

TEST(GlContext, MimicGlForcesTheBackendAndRejectsUnknownNames) {
  ScopedUnset forced("MIMIC_GL");
  ::setenv("MIMIC_GL", "egl", 1);
  auto egl = GlContext::createHidden();
  ASSERT_TRUE(egl) << egl.error().message;
  EXPECT_EQ((*egl)->backend(), GlBackend::kEgl);
  egl->reset();
  ::setenv("MIMIC_GL", "vulkan", 1);
  auto bad = GlContext::createHidden();
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("MIMIC_GL=vulkan"), std::string::npos) << bad.error().message;
  ::unsetenv("MIMIC_GL");
}

TEST(GlContext, TwoEglContextsShareTheDisplayAndOutliveEachOther) {
  ScopedUnset display("DISPLAY"), wayland("WAYLAND_DISPLAY");
  auto first = GlContext::createHidden(GlBackend::kEgl);
  auto second = GlContext::createHidden(GlBackend::kEgl);
  ASSERT_TRUE(first && second);
  (*first)->makeCurrent();
  EXPECT_EQ(clearAndRead({1, 2, 3}), (std::array<int, 3>{1, 2, 3}));
  (*second)->makeCurrent();
  EXPECT_EQ(clearAndRead({4, 5, 6}), (std::array<int, 3>{4, 5, 6}));
  // Destroying the first must not terminate the display under the second.
  first->reset();
  (*second)->makeCurrent();
  EXPECT_EQ(clearAndRead({7, 8, 9}), (std::array<int, 3>{7, 8, 9}));
  second->reset();
  // And a context made after both are gone initialises the display again.
  auto third = GlContext::createHidden(GlBackend::kEgl);
  ASSERT_TRUE(third) << third.error().message;
  EXPECT_EQ(clearAndRead({250, 0, 125}), (std::array<int, 3>{250, 0, 125}));
}

}  // namespace
}  // namespace mimic::render
