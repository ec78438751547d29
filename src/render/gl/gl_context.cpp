#include "render/gl/gl_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>

#include <cstdlib>

namespace mimic::render {
namespace {

int gLiveContexts = 0;

std::string lastGlfwError() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

}  // namespace

core::Result<std::unique_ptr<GlContext>> GlContext::createHidden() {
  if (gLiveContexts == 0 && !glfwInit()) {
    const char* display = std::getenv("DISPLAY");
    return core::fail("cannot create an OpenGL context: " + lastGlfwError() +
                      (display ? "" : " (DISPLAY is not set; run under xvfb-run)"));
  }
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* window = glfwCreateWindow(16, 16, "mimic offscreen", nullptr, nullptr);
  if (!window) {
    std::string reason = lastGlfwError();
    if (gLiveContexts == 0) glfwTerminate();
    return core::fail("cannot create an OpenGL 3.3 core context: " + reason);
  }
  ++gLiveContexts;
  glfwMakeContextCurrent(window);
  return std::unique_ptr<GlContext>(new GlContext(window));
}

GlContext::~GlContext() {
  glfwDestroyWindow(window_);
  if (--gLiveContexts == 0) glfwTerminate();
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
