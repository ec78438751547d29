# One test binary per module (tests/<module>/*.cpp), labelled by module; GL tests carry "gl".
set(MIMIC_TEST_DEFS MIMIC_SHARED_DIR="${MIMIC_SHARED_DIR}" MIMIC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    MIMIC_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-tmp)
function(mimic_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(mimic_tests_${module} ${sources})
  target_link_libraries(mimic_tests_${module} PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(mimic_tests_${module} PRIVATE ${MIMIC_TEST_DEFS}
                             MIMIC_BINARY="$<TARGET_FILE:mimic>")
  if(module STREQUAL "app" OR module STREQUAL "avatar")
    add_dependencies(mimic_tests_${module} mimic)  # these tests also run the binary
  endif()
  gtest_discover_tests(mimic_tests_${module} PROPERTIES LABELS ${module} DISCOVERY_TIMEOUT 60)
endfunction()
mimic_module_tests(core mimic::core)
mimic_module_tests(capture mimic::capture)
mimic_module_tests(analysis mimic::analysis)
mimic_module_tests(avatar mimic::avatar)
mimic_module_tests(render mimic::render)
mimic_module_tests(app mimic_app dlib::dlib)  # dlib: tests compare with dlib run directly
# The CI skip policy of scripts/test (scripts/check-skips) on hand-written ctest logs.
add_test(NAME Scripts.CheckSkips COMMAND bash ${CMAKE_SOURCE_DIR}/tests/scripts/check_skips_test.sh)
set_tests_properties(Scripts.CheckSkips PROPERTIES LABELS scripts)
# The meshopt decoding test compares with libmeshoptimizer called directly.
find_package(meshoptimizer REQUIRED)
target_link_libraries(mimic_tests_avatar PRIVATE meshoptimizer::meshoptimizer)
# The loader and retargeter tests read the default avatar that the build writes.
add_dependencies(mimic_tests_avatar default_avatar)
