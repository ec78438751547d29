file(GLOB MIMIC_CAPTURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mimic_capture STATIC ${MIMIC_CAPTURE_SOURCES})
add_library(mimic::capture ALIAS mimic_capture)
mimic_precompile(mimic_capture opencv2/core.hpp opencv2/imgproc.hpp spdlog/spdlog.h vector string)
target_link_libraries(mimic_capture PUBLIC mimic::core opencv_core opencv_imgproc opencv_imgcodecs
                      opencv_videoio PRIVATE PkgConfig::V4L2 nlohmann_json::nlohmann_json)
