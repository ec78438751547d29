// What every OpenGL user of the program shares: GLFW's process-wide initialisation and the
// shader compile/link helper.
//
// GLFW is initialised by the first acquireGlfw() and terminated by the matching last
// releaseGlfw(), so a window and offscreen contexts can coexist and be destroyed in any order.
// Thread safety: GLFW requires the main thread for all of these; no locking is done.
#pragma once

#include <string>

#include "core/error.h"

struct GLFWwindow;

namespace mimic::render {

// Initialises GLFW if no one holds it yet. The error names the reason and, when no display is
// set, what to do about it. `what` starts the message ("cannot open a window").
core::Result<void> acquireGlfw(const std::string& what);
void releaseGlfw();

// The last GLFW error text, or "unknown GLFW error".
std::string lastGlfwError();
// How many hold GLFW (windows and GLFW offscreen contexts); 0 when it is not initialised.
int glfwUsers();

// Makes a GLFW window's context current on this thread. libglvnd lets a thread have one
// window-system API's context current at a time, so an EGL context current here (an offscreen
// GlContext) is released first.
void makeWindowCurrent(GLFWwindow* window);
// Releases this thread's current EGL context, if any; needed before glfwCreateWindow too, which
// makes the new window's context current for a moment.
void releaseCurrentEgl();

// Compiles and links a GLSL program; needs a current context. The error carries the
// compiler or linker log and starts with `what` ("avatar shader").
core::Result<unsigned> linkProgram(const char* vertexSource, const char* fragmentSource,
                                   const std::string& what);

}  // namespace mimic::render
