// A GLFW window that shows BGR images as a texture on a letterboxed quad (OpenGL 3.3 core).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>

#include <algorithm>

#include "render/frame_sink.h"
#include "render/gl/gl_library.h"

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

// Fraction of the window (x, y) the letterboxed image covers.
cv::Point2f letterboxScale(cv::Size image, int width, int height) {
  const float imageAspect = static_cast<float>(image.width) / image.height;
  const float windowAspect = height > 0 ? static_cast<float>(width) / height : 1.0f;
  return {std::min(1.0f, imageAspect / windowAspect), std::min(1.0f, windowAspect / imageAspect)};
}

class WindowSink final : public FrameSink {
 public:
  WindowSink(GLFWwindow* window, cv::Size size, unsigned program)
      : window_(window), size_(size), program_(program) {
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int) {
      if (action == GLFW_PRESS && key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(w, GLFW_TRUE);
    });
    glfwSetCharCallback(window_, [](GLFWwindow* w, unsigned codepoint) {
      self(w)->events_.push_back({InputEvent::Kind::kChar, codepoint, {}});
    });
    glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int) {
      if (button != GLFW_MOUSE_BUTTON_LEFT) return;
      double x = 0, y = 0;
      glfwGetCursorPos(w, &x, &y);
      WindowSink* s = self(w);
      s->events_.push_back({action == GLFW_PRESS ? InputEvent::Kind::kMousePress
                                                 : InputEvent::Kind::kMouseRelease,
                            0, s->toImage(x, y)});
    });
    glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
      WindowSink* s = self(w);
      s->events_.push_back({InputEvent::Kind::kMouseMove, 0, s->toImage(x, y)});
    });
    makeWindowCurrent(window_);
    glfwSwapInterval(0);  // the pipeline paces itself; vsync would throttle replays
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
    makeWindowCurrent(window_);
    glDeleteTextures(1, &texture_);
    glDeleteVertexArrays(1, &vao_);
    glDeleteProgram(program_);
    glfwDestroyWindow(window_);
    releaseGlfw();
  }

  core::Result<void> show(const cv::Mat& bgr) override {
    if (bgr.size() != size_ || bgr.type() != CV_8UC3)
      return core::fail("window: frame size changed mid-stream");
    makeWindowCurrent(window_);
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
    const cv::Point2f scale = letterboxScale(size_, fbWidth, fbHeight);
    glUseProgram(program_);
    glUniform2f(glGetUniformLocation(program_, "scale"), scale.x, scale.y);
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

  void takeEvents(std::vector<InputEvent>& out) override {
    out.insert(out.end(), events_.begin(), events_.end());
    events_.clear();
  }

  core::Result<void> finish() override { return {}; }

 private:
  static WindowSink* self(GLFWwindow* w) {
    return static_cast<WindowSink*>(glfwGetWindowUserPointer(w));
  }

  // Cursor position (window coordinates) -> image pixels, undoing the letterbox.
  cv::Point2f toImage(double x, double y) const {
    int width = 0, height = 0;
    glfwGetWindowSize(window_, &width, &height);
    const cv::Point2f scale = letterboxScale(size_, width, height);
    const double shownW = scale.x * width, shownH = scale.y * height;
    if (shownW <= 0 || shownH <= 0) return {-1, -1};
    return {static_cast<float>((x - (width - shownW) / 2) / shownW * size_.width),
            static_cast<float>((y - (height - shownH) / 2) / shownH * size_.height)};
  }

  GLFWwindow* window_;
  cv::Size size_;
  GLuint program_ = 0, vao_ = 0, texture_ = 0;
  std::vector<InputEvent> events_;
};

}  // namespace

core::Result<std::unique_ptr<FrameSink>> openWindowSink(const std::string& title, cv::Size size) {
  if (auto glfw = acquireGlfw("cannot open a window"); !glfw)
    return core::fail(glfw.error().message + " (use --headless --out file.mp4)");
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  releaseCurrentEgl();  // GLFW makes the new context current while creating it
  GLFWwindow* window = glfwCreateWindow(size.width, size.height, title.c_str(), nullptr, nullptr);
  if (!window) {
    std::string reason = lastGlfwError();
    releaseGlfw();
    return core::fail("cannot open a window: " + reason);
  }
  makeWindowCurrent(window);
  auto program = linkProgram(kVertexShader, kFragmentShader, "window shader");
  if (!program) {
    glfwDestroyWindow(window);
    releaseGlfw();
    return std::unexpected(program.error());
  }
  return std::unique_ptr<FrameSink>(new WindowSink(window, size, *program));
}

}  // namespace mimic::render
