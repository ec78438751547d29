// A GLFW window that shows BGR images as a texture on a full-window quad (OpenGL 3.3 core).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>

#include <algorithm>
#include <spdlog/spdlog.h>

#include "render/frame_sink.h"

namespace mimic::render {
namespace {

const char* kVertexShader = R"(#version 330 core
out vec2 uv;
uniform vec2 scale;
void main() {
  // Two triangles covering the letterboxed image area, generated from gl_VertexID.
  vec2 corner = vec2((gl_VertexID == 1 || gl_VertexID == 4 || gl_VertexID == 5) ? 1.0 : 0.0,
                     (gl_VertexID == 2 || gl_VertexID == 3 || gl_VertexID == 5) ? 1.0 : 0.0);
  uv = vec2(corner.x, 1.0 - corner.y);
  gl_Position = vec4((corner * 2.0 - 1.0) * scale, 0.0, 1.0);
})";

const char* kFragmentShader = R"(#version 330 core
in vec2 uv;
out vec4 colour;
uniform sampler2D image;
void main() { colour = vec4(texture(image, uv).bgr, 1.0); })";

std::string lastGlfwError() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

GLuint compile(GLenum type, const char* source) {
  GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    spdlog::error("window shader: {}", log);
  }
  return shader;
}

class WindowSink final : public FrameSink {
 public:
  WindowSink(GLFWwindow* window, cv::Size size) : window_(window), size_(size) {
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(1);
    program_ = glCreateProgram();
    GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    glAttachShader(program_, vs);
    glAttachShader(program_, fs);
    glLinkProgram(program_);
    glDeleteShader(vs);
    glDeleteShader(fs);
    glGenVertexArrays(1, &vao_);
    glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, size.width, size.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                 nullptr);
  }

  ~WindowSink() override {
    glfwMakeContextCurrent(window_);
    glDeleteTextures(1, &texture_);
    glDeleteVertexArrays(1, &vao_);
    glDeleteProgram(program_);
    glfwDestroyWindow(window_);
    glfwTerminate();
  }

  core::Result<void> show(const cv::Mat& bgr) override {
    if (bgr.size() != size_ || bgr.type() != CV_8UC3)
      return core::fail("window: frame size changed mid-stream");
    glfwMakeContextCurrent(window_);
    int fbWidth = 0, fbHeight = 0;
    glfwGetFramebufferSize(window_, &fbWidth, &fbHeight);
    glViewport(0, 0, fbWidth, fbHeight);
    glClearColor(0.08f, 0.08f, 0.1f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(bgr.step / 3));
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, size_.width, size_.height, GL_RGB, GL_UNSIGNED_BYTE,
                    bgr.data);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    // Letterbox: keep the image's aspect ratio inside the framebuffer.
    const float imageAspect = static_cast<float>(size_.width) / size_.height;
    const float windowAspect = fbHeight > 0 ? static_cast<float>(fbWidth) / fbHeight : 1.0f;
    const float sx = std::min(1.0f, imageAspect / windowAspect);
    const float sy = std::min(1.0f, windowAspect / imageAspect);
    glUseProgram(program_);
    glUniform2f(glGetUniformLocation(program_, "scale"), sx, sy);
    glUniform1i(glGetUniformLocation(program_, "image"), 0);
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 6);
    glfwSwapBuffers(window_);
    glfwPollEvents();
    return {};
  }

  bool closeRequested() override {
    glfwPollEvents();
    return glfwWindowShouldClose(window_) != 0;
  }

  core::Result<void> finish() override { return {}; }

 private:
  GLFWwindow* window_;
  cv::Size size_;
  GLuint program_ = 0, vao_ = 0, texture_ = 0;
};

void keyCallback(GLFWwindow* window, int key, int, int action, int) {
  if (action == GLFW_PRESS && (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q))
    glfwSetWindowShouldClose(window, GLFW_TRUE);
}

}  // namespace

core::Result<std::unique_ptr<FrameSink>> openWindowSink(const std::string& title, cv::Size size) {
  if (!glfwInit())
    return core::fail("cannot open a window: " + lastGlfwError() +
                      " (no display? use --headless --out file.mp4)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* window = glfwCreateWindow(size.width, size.height, title.c_str(), nullptr, nullptr);
  if (!window) {
    std::string reason = lastGlfwError();
    glfwTerminate();
    return core::fail("cannot open a window: " + reason);
  }
  glfwSetKeyCallback(window, keyCallback);
  return std::unique_ptr<FrameSink>(new WindowSink(window, size));
}

}  // namespace mimic::render
