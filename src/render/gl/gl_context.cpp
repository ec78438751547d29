#include "render/gl/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "render/gl/gl_library.h"

namespace mimic::render {
namespace {

std::string eglErrorText(const std::string& what) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(eglGetError()));
  return what + " (EGL error " + code + ")";
}

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

// The process's one EGL display, initialised by the first EGL context and terminated with the
// last (eglTerminate would invalidate every context of the display).
struct EglDisplay {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string platform;
  int users = 0;
};
EglDisplay gEgl;

core::Result<void> acquireEglDisplay() {
  if (gEgl.users > 0) {
    ++gEgl.users;
    return {};
  }
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(clientExtensions, "EGL_EXT_platform_base"))
    return core::fail("EGL has no EGL_EXT_platform_base (install libegl1 and libegl-mesa0)");
  auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!getPlatformDisplay) return core::fail("EGL lacks eglGetPlatformDisplayEXT");
  std::string reasons;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLint major = 0, minor = 0;
  if (hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless")) {
    display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display != EGL_NO_DISPLAY && eglInitialize(display, &major, &minor)) {
      gEgl.platform = "EGL surfaceless";
    } else {
      reasons += eglErrorText("the surfaceless platform does not initialise") + "; ";
      display = EGL_NO_DISPLAY;
    }
  } else {
    reasons += "no EGL_MESA_platform_surfaceless; ";
  }
  if (display == EGL_NO_DISPLAY && hasExtension(clientExtensions, "EGL_EXT_platform_device")) {
    auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(
        eglGetProcAddress("eglQueryDevicesEXT"));
    EGLint count = 0;
    std::vector<EGLDeviceEXT> devices(8);
    if (queryDevices && queryDevices(static_cast<EGLint>(devices.size()), devices.data(), &count)) {
      for (EGLint i = 0; i < count && display == EGL_NO_DISPLAY; ++i) {
        display = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (display != EGL_NO_DISPLAY && eglInitialize(display, &major, &minor))
          gEgl.platform = "EGL device";
        else
          display = EGL_NO_DISPLAY;
      }
    }
    if (display == EGL_NO_DISPLAY) reasons += eglErrorText("no EGL device initialises") + "; ";
  }
  if (display == EGL_NO_DISPLAY)
    return core::fail(reasons + "install libegl-mesa0 and libgl1-mesa-dri");
  gEgl.display = display;
  gEgl.users = 1;
  return {};
}

void releaseEglDisplay() {
  if (gEgl.users > 0 && --gEgl.users == 0) {
    eglTerminate(gEgl.display);
    gEgl.display = EGL_NO_DISPLAY;
  }
}

bool haveDisplay() {
  return std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr;
}

// Creates an OpenGL 3.3 core context on the shared display, or says why not.
core::Result<EGLContext> createEglContext() {
  if (auto d = acquireEglDisplay(); !d) return std::unexpected(d.error());
  auto failAndRelease = [](const std::string& reason) {
    releaseEglDisplay();
    return core::fail(reason);
  };
  const char* extensions = eglQueryString(gEgl.display, EGL_EXTENSIONS);
  if (!hasExtension(extensions, "EGL_KHR_surfaceless_context"))
    return failAndRelease("the EGL display lacks EGL_KHR_surfaceless_context");
  if (!eglBindAPI(EGL_OPENGL_API))
    return failAndRelease(eglErrorText("EGL does not offer desktop OpenGL"));
  // No surface is ever drawn to, so any config will do, or none.
  EGLConfig config = nullptr;
  if (!hasExtension(extensions, "EGL_KHR_no_config_context")) {
    const EGLint wanted[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint count = 0;
    if (!eglChooseConfig(gEgl.display, wanted, &config, 1, &count) || count == 0)
      return failAndRelease("no EGL config renders desktop OpenGL");
  }
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_CONTEXT_OPENGL_FORWARD_COMPATIBLE, EGL_TRUE, EGL_NONE};
  EGLContext context = eglCreateContext(gEgl.display, config, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT)
    return failAndRelease(eglErrorText("no OpenGL 3.3 core context"));
  return context;
}

}  // namespace

core::Result<std::unique_ptr<GlContext>> GlContext::createHidden(GlBackend backend) {
  if (backend == GlBackend::kAuto) {
    if (const char* forced = std::getenv("MIMIC_GL")) {
      if (std::strcmp(forced, "egl") == 0) return createHidden(GlBackend::kEgl);
      if (std::strcmp(forced, "glfw") == 0) return createHidden(GlBackend::kGlfw);
      if (*forced) return core::fail(std::string("MIMIC_GL=") + forced + ": expected egl or glfw");
    }
    const GlBackend first = haveDisplay() ? GlBackend::kGlfw : GlBackend::kEgl;
    const GlBackend second = first == GlBackend::kEgl ? GlBackend::kGlfw : GlBackend::kEgl;
    auto context = createHidden(first);
    if (context) return context;
    auto other = createHidden(second);
    if (other) return other;
    return core::fail(context.error().message + "; " + other.error().message);
  }
  if (backend == GlBackend::kEgl) {
    auto egl = createEglContext();
    if (!egl) return core::fail("cannot create an OpenGL context with EGL: " + egl.error().message);
    std::unique_ptr<GlContext> context(new GlContext());
    context->eglContext_ = *egl;
    context->backendName_ = gEgl.platform;
    context->makeCurrent();
    if (eglGetCurrentContext() != *egl)  // the destructor releases the context and display
      return core::fail(eglErrorText("cannot make the EGL context current"));
    return context;
  }
  if (auto glfw = acquireGlfw("cannot create an OpenGL context with GLFW"); !glfw)
    return std::unexpected(glfw.error());
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  releaseCurrentEgl();  // GLFW makes the new context current while creating it
  GLFWwindow* window = glfwCreateWindow(16, 16, "mimic offscreen", nullptr, nullptr);
  if (!window) {
    std::string reason = lastGlfwError();
    releaseGlfw();
    return core::fail("cannot create an OpenGL 3.3 core context with GLFW: " + reason);
  }
  std::unique_ptr<GlContext> context(new GlContext());
  context->window_ = window;
  context->backendName_ = "GLFW hidden window";
  context->makeCurrent();
  return context;
}

GlContext::~GlContext() {
  if (window_) {
    glfwDestroyWindow(window_);
    releaseGlfw();
  } else if (eglContext_) {
    if (eglGetCurrentContext() == eglContext_)
      eglMakeCurrent(gEgl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(gEgl.display, eglContext_);
    releaseEglDisplay();
  }
}

void GlContext::makeCurrent() {
  if (window_) {
    makeWindowCurrent(window_);
  } else {
    // libglvnd lets a thread have one window-system API's context current: release GLFW's.
    if (glfwUsers() > 0 && glfwGetCurrentContext()) glfwMakeContextCurrent(nullptr);
    eglMakeCurrent(gEgl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, eglContext_);
  }
}

std::string GlContext::version() const {
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return v ? v : "";
}

std::string GlContext::renderer() const {
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return v ? v : "";
}

}  // namespace mimic::render
