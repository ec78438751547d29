add_subdirectory(outputs)
file(GLOB MIMIC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM MIMIC_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# Everything but main() lives in a library so tests can drive the commands in-process.
add_library(mimic_app STATIC ${MIMIC_APP_SOURCES})
mimic_precompile(mimic_app CLI/CLI.hpp nlohmann/json.hpp spdlog/spdlog.h opencv2/core.hpp
                 opencv2/imgproc.hpp Eigen/Dense vector string)
target_link_libraries(mimic_app PUBLIC mimic::app_outputs mimic::render mimic::avatar mimic::avatar_learning mimic::analysis mimic::capture
                      mimic::core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(mimic_app PRIVATE MIMIC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           MIMIC_VERSION="${PROJECT_VERSION}")
add_executable(mimic main.cpp)
target_compile_definitions(mimic PRIVATE MIMIC_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(mimic PRIVATE mimic_app)
