#include "render/gl/gl_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>

#include "render/gl/gl_library.h"

namespace mimic::render {

core::Result<std::unique_ptr<GlContext>> GlContext::createHidden() {
  if (auto glfw = acquireGlfw("cannot create an OpenGL context"); !glfw)
    return std::unexpected(glfw.error());
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* window = glfwCreateWindow(16, 16, "mimic offscreen", nullptr, nullptr);
  if (!window) {
    std::string reason = lastGlfwError();
    releaseGlfw();
    return core::fail("cannot create an OpenGL 3.3 core context: " + reason);
  }
  glfwMakeContextCurrent(window);
  return std::unique_ptr<GlContext>(new GlContext(window));
}

GlContext::~GlContext() {
  glfwDestroyWindow(window_);
  releaseGlfw();
}

void GlContext::makeCurrent() { glfwMakeContextCurrent(window_); }

std::string GlContext::version() const {
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return v ? v : "";
}

std::string GlContext::renderer() const {
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return v ? v : "";
}

}  // namespace mimic::render
