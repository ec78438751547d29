// GLSL 3.30 sources of the avatar renderer (compiled with gl_library.h's linkProgram).
#pragma once

namespace mimic::render {

extern const char* const kAvatarVertexShader;
extern const char* const kAvatarFragmentShader;
extern const char* const kBackgroundVertexShader;
extern const char* const kBackgroundFragmentShader;

}  // namespace mimic::render
