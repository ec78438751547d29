// A window (GLFW, GLX under X) beside an offscreen EGL context in one thread, as `replay` does
// with MIMIC_GL=egl under a display: libglvnd allows one window-system API's context current
// per thread, so each side must release the other's before making its own current (and GLFW
// makes a new window's context current while creating it). Needs a display: label "window",
// run under xvfb-run (scripts/test does); skipped without one.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/core.hpp>

#include "render/frame_sink.h"
#include "render/gl/gl_context.h"

namespace mimic::render {
namespace {

// Clears a 2x2 framebuffer object of the current context to grey `level` and reads it back.
int clearAndReadGrey(int level) {
  GLuint fbo = 0, colour = 0;
  glGenFramebuffers(1, &fbo);
  glGenRenderbuffers(1, &colour);
  glBindRenderbuffer(GL_RENDERBUFFER, colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 2, 2);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
  glViewport(0, 0, 2, 2);
  glClearColor(level / 255.0f, level / 255.0f, level / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  unsigned char pixel[4] = {0, 0, 0, 0};
  glReadPixels(0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteRenderbuffers(1, &colour);
  glDeleteFramebuffers(1, &fbo);
  return pixel[0];
}

TEST(GlWindow, EglOffscreenContextAndAGlfwWindowTakeTurns) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (scripts/test runs under xvfb-run)";
  auto offscreen = GlContext::createHidden(GlBackend::kEgl);
  ASSERT_TRUE(offscreen) << offscreen.error().message;
  EXPECT_EQ(clearAndReadGrey(40), 40);
  // Opening the window while the EGL context is current used to abort with X's BadAccess.
  auto window = openWindowSink("mimic test", {64, 48});
  ASSERT_TRUE(window) << window.error().message;
  const cv::Mat image(48, 64, CV_8UC3, cv::Scalar(0, 128, 255));
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE((*window)->show(image));
    (*offscreen)->makeCurrent();
    EXPECT_EQ(clearAndReadGrey(100 + i), 100 + i) << "round " << i;
  }
  window->reset();
  (*offscreen)->makeCurrent();
  EXPECT_EQ(clearAndReadGrey(7), 7);
}

}  // namespace
}  // namespace mimic::render
