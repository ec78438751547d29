// An OpenGL 3.3 core context for offscreen rendering; all drawing goes to framebuffer objects.
// Two backends:
// - EGL on Mesa's surfaceless platform (EGL_MESA_platform_surfaceless, falling back to the
//   first EGL device of EGL_EXT_platform_device): needs no X server, so headless runs and the
//   GL tests render on a machine without a display.
// - a hidden GLFW window (GLX or Wayland): used when a display is set, so a window and the
//   offscreen context share the same window-system API.
// kAuto picks EGL when neither DISPLAY nor WAYLAND_DISPLAY is set and GLFW otherwise, and tries
// the other when the first one fails; MIMIC_GL=egl|glfw in the environment forces one.
// GL entry points are called through libglvnd's libGL, whose dispatch follows whichever
// context (EGL or GLX) is current, so the renderers are the same code for both.
//
// Thread safety: a context is current on one thread at a time; create, use and destroy it on
// the same thread (GLFW requires the main thread for window creation). GLFW itself is shared with
// windows through gl_library.h; the EGL display is shared by all EGL contexts (reference-counted).
#pragma once

#include <memory>
#include <string>

#include "core/error.h"

struct GLFWwindow;

namespace mimic::render {

enum class GlBackend { kAuto, kEgl, kGlfw };

class GlContext {
 public:
  // Fails with a message naming the reason of each backend tried (no display, no EGL platform,
  // no OpenGL 3.3 core) rather than aborting, so the application can explain.
  static core::Result<std::unique_ptr<GlContext>> createHidden(GlBackend backend = GlBackend::kAuto);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void makeCurrent();
  GlBackend backend() const { return window_ ? GlBackend::kGlfw : GlBackend::kEgl; }
  // "EGL surfaceless", "EGL device" or "GLFW hidden window".
  std::string backendName() const { return backendName_; }
  // "4.5 (Core Profile) Mesa 22.3.6" and "llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string version() const;
  std::string renderer() const;

 private:
  GlContext() = default;
  GLFWwindow* window_ = nullptr;  // GLFW backend
  void* eglContext_ = nullptr;    // EGL backend (an EGLContext)
  std::string backendName_;
};

}  // namespace mimic::render
