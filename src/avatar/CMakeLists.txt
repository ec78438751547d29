# Three libraries, dependencies one way:
#   mimic_avatar_motion    src/avatar/motion/: what runs per frame (the motion models, the
#                          closed-loop simulation, the dynamics parameters and their JSON, the
#                          AR noise generator, the canonical frame). Links no learning code.
#   mimic_avatar_learning  src/avatar/learning/: what learns or evaluates the dynamics from
#                          recordings (identification, AR fits, clustering, transitions,
#                          variability, person adaptation, training, evaluation).
#   mimic_avatar           the rest of src/avatar (model, retarget, drive), on the runtime.
file(GLOB MIMIC_AVATAR_MOTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/motion/*.cpp)
add_library(mimic_avatar_motion STATIC ${MIMIC_AVATAR_MOTION_SOURCES})
add_library(mimic::avatar_motion ALIAS mimic_avatar_motion)
mimic_precompile(mimic_avatar_motion Eigen/Dense nlohmann/json.hpp vector string)
target_link_libraries(mimic_avatar_motion PUBLIC mimic::analysis mimic::core Eigen3::Eigen
                      nlohmann_json::nlohmann_json)

file(GLOB MIMIC_AVATAR_LEARNING_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/learning/*.cpp)
add_library(mimic_avatar_learning STATIC ${MIMIC_AVATAR_LEARNING_SOURCES})
add_library(mimic::avatar_learning ALIAS mimic_avatar_learning)
mimic_precompile(mimic_avatar_learning Eigen/Dense nlohmann/json.hpp vector string)
target_link_libraries(mimic_avatar_learning PUBLIC mimic::avatar_motion)

file(GLOB_RECURSE MIMIC_AVATAR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER MIMIC_AVATAR_SOURCES EXCLUDE REGEX "^${CMAKE_CURRENT_SOURCE_DIR}/(motion|learning)/")
if(MIMIC_AVATAR_SOURCES)
  add_library(mimic_avatar STATIC ${MIMIC_AVATAR_SOURCES})
  mimic_precompile(mimic_avatar Eigen/Dense nlohmann/json.hpp opencv2/core.hpp vector string)
else()
  add_library(mimic_avatar INTERFACE)
endif()
add_library(mimic::avatar ALIAS mimic_avatar)
if(MIMIC_AVATAR_SOURCES)
  target_link_libraries(mimic_avatar PUBLIC mimic::avatar_motion mimic::analysis Eigen3::Eigen
                        nlohmann_json::nlohmann_json)
  # drive/react_rules.cpp reads the --react TOML.
  target_link_libraries(mimic_avatar PRIVATE tomlplusplus::tomlplusplus)
else()
  target_link_libraries(mimic_avatar INTERFACE mimic::avatar_motion mimic::analysis)
endif()
# Per-folder extra links (glTF, meshoptimizer), kept beside the code that needs them.
include(${CMAKE_CURRENT_SOURCE_DIR}/model/link.cmake OPTIONAL)
