// GLSL 3.30 sources of the avatar renderer and a helper that compiles and links them.
// Requirements: a current OpenGL 3.3 core context.
#pragma once

#include "core/error.h"

namespace mimic::render {

extern const char* const kAvatarVertexShader;
extern const char* const kAvatarFragmentShader;
extern const char* const kBackgroundVertexShader;
extern const char* const kBackgroundFragmentShader;

// The program name, or an error carrying the compiler/linker log.
core::Result<unsigned> linkProgram(const char* vertexSource, const char* fragmentSource);

}  // namespace mimic::render
