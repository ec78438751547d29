// An OpenGL 3.3 core context for offscreen rendering: a hidden GLFW window whose default
// framebuffer is never shown (all drawing goes to framebuffer objects).
//
// Thread safety: a context is current on one thread at a time; create, use and destroy it on
// the same thread (GLFW requires the main thread for window creation). GLFW itself is shared with
// windows through gl_library.h.
#pragma once

#include <memory>
#include <string>

#include "core/error.h"

struct GLFWwindow;

namespace mimic::render {

class GlContext {
 public:
  // Fails with a message naming the reason (no display, no OpenGL 3.3 core) rather than
  // aborting, so GL tests can skip and the application can fall back or explain.
  static core::Result<std::unique_ptr<GlContext>> createHidden();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void makeCurrent();
  // "4.5 (Core Profile) Mesa 22.3.6" and "llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string version() const;
  std::string renderer() const;

 private:
  explicit GlContext(GLFWwindow* window) : window_(window) {}
  GLFWwindow* window_;
};

}  // namespace mimic::render
