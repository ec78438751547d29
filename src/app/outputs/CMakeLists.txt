# Outputs beyond the window (pose_sink.h): sinks of the AvatarPose stream the main thread feeds.
file(GLOB MIMIC_APP_OUTPUTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mimic_app_outputs STATIC ${MIMIC_APP_OUTPUTS_SOURCES})
add_library(mimic::app_outputs ALIAS mimic_app_outputs)
# liblo (PkgConfig::LIBLO, found at the top): OSC encoding for the VMC sink (vmc_sink.h).
target_link_libraries(mimic_app_outputs PUBLIC mimic::avatar mimic::analysis mimic::core
                      PRIVATE PkgConfig::LIBLO)
