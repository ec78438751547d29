#include "render/gl/gl_library.h"

#include <EGL/egl.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>

#include <cstdlib>

namespace mimic::render {
namespace {

int gUsers = 0;

core::Result<GLuint> compile(GLenum type, const char* source, const std::string& what) {
  GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    return core::fail(what + " does not compile: " + log);
  }
  return shader;
}

}  // namespace

std::string lastGlfwError() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

int glfwUsers() { return gUsers; }

void releaseCurrentEgl() {
  if (eglGetCurrentContext() != EGL_NO_CONTEXT)
    eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

void makeWindowCurrent(GLFWwindow* window) {
  releaseCurrentEgl();
  glfwMakeContextCurrent(window);
}

core::Result<void> acquireGlfw(const std::string& what) {
  if (gUsers == 0 && !glfwInit()) {
    const bool noDisplay = std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr;
    return core::fail(what + ": " + lastGlfwError() +
                      (noDisplay ? " (no display: DISPLAY is not set)" : ""));
  }
  ++gUsers;
  return {};
}

void releaseGlfw() {
  if (gUsers > 0 && --gUsers == 0) glfwTerminate();
}

core::Result<unsigned> linkProgram(const char* vertexSource, const char* fragmentSource,
                                   const std::string& what) {
  auto vs = compile(GL_VERTEX_SHADER, vertexSource, what);
  if (!vs) return std::unexpected(vs.error());
  auto fs = compile(GL_FRAGMENT_SHADER, fragmentSource, what);
  if (!fs) {
    glDeleteShader(*vs);
    return std::unexpected(fs.error());
  }
  GLuint program = glCreateProgram();
  glAttachShader(program, *vs);
  glAttachShader(program, *fs);
  glLinkProgram(program);
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    return core::fail(what + " program does not link: " + log);
  }
  return program;
}

}  // namespace mimic::render
