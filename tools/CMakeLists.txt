# Tools run by the build. make_default_avatar writes the default avatar into the build tree.
add_executable(make_default_avatar ${CMAKE_CURRENT_LIST_DIR}/make_default_avatar.cpp)
target_link_libraries(make_default_avatar PRIVATE mimic::avatar TinyGLTF::TinyGLTF)
set(MIMIC_DEFAULT_AVATAR ${CMAKE_BINARY_DIR}/assets/default_head.glb)
add_custom_command(
  OUTPUT ${MIMIC_DEFAULT_AVATAR}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/assets
  COMMAND make_default_avatar ${MIMIC_DEFAULT_AVATAR}
  DEPENDS make_default_avatar
  COMMENT "Generating the default avatar ${MIMIC_DEFAULT_AVATAR}")
add_custom_target(default_avatar ALL DEPENDS ${MIMIC_DEFAULT_AVATAR})
# For people picking landmark vertices by hand (see its header); not built by default.
add_executable(avatar_vertex_sheet EXCLUDE_FROM_ALL ${CMAKE_CURRENT_LIST_DIR}/avatar_vertex_sheet.cpp)
target_link_libraries(avatar_vertex_sheet PRIVATE mimic::render)
# The measurement behind the ARKit avatars' drive route (see its header); not built by default.
add_executable(avatar_route_compare EXCLUDE_FROM_ALL ${CMAKE_CURRENT_LIST_DIR}/avatar_route_compare.cpp)
target_link_libraries(avatar_route_compare PRIVATE mimic::render)
