file(GLOB_RECURSE MIMIC_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mimic_analysis STATIC ${MIMIC_ANALYSIS_SOURCES})
add_library(mimic::analysis ALIAS mimic_analysis)
mimic_precompile(mimic_analysis Eigen/Dense opencv2/core.hpp opencv2/imgproc.hpp vector string)
target_link_libraries(mimic_analysis PUBLIC mimic::capture Eigen3::Eigen PRIVATE dlib::dlib
                      nlohmann_json::nlohmann_json)  # json: the trace reader (fitting/fit_trace)
target_compile_definitions(mimic_analysis PUBLIC MIMIC_DLIB_MODEL="${MIMIC_DLIB_MODEL}")
# Convex hulls for the expression manifold (thesis 3.2.2.1): Debian libqhull-dev.
find_package(Qhull REQUIRED)
target_link_libraries(mimic_analysis PRIVATE Qhull::qhull_r)
