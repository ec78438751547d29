file(GLOB_RECURSE MIMIC_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mimic_render STATIC ${MIMIC_RENDER_SOURCES})
add_library(mimic::render ALIAS mimic_render)
mimic_precompile(mimic_render opencv2/core.hpp opencv2/imgproc.hpp Eigen/Core vector string)
target_link_libraries(mimic_render PUBLIC mimic::avatar mimic::analysis glm::glm
                      PRIVATE glfw OpenGL::GL OpenGL::EGL)
include(${CMAKE_CURRENT_SOURCE_DIR}/gl/link.cmake OPTIONAL)
