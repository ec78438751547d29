# Compiled file by file (no unity batches, cmake/MimicBuild.cmake): the test files
# keep same-named helpers in their anonymous namespaces; the precompiled headers still apply.
set(CMAKE_UNITY_BUILD OFF)
# One test binary per module (tests/<module>/*.cpp), labelled by module. GL tests also carry "gl"
# (`ctest -L gl`): the tests that need an OpenGL context (EGL, no display needed) to pass; window
# tests carry "window" instead: they need a display (xvfb-run) and skip without one. Both are
# named by regular expressions given to mimic_module_tests (GL_TESTS, WINDOW_TESTS, matched
# against "Suite.Test").
set(MIMIC_TEST_DEFS MIMIC_SHARED_DIR="${MIMIC_SHARED_DIR}" MIMIC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    MIMIC_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-tmp)
function(mimic_module_tests module)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "GL_TESTS;WINDOW_TESTS" "")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target mimic_tests_${module})
  add_executable(${target} ${sources})
  if(module STREQUAL "core")  # core links neither OpenCV nor Eigen
    mimic_precompile(${target} gtest/gtest.h gmock/gmock.h vector string)
  elseif(module STREQUAL "capture")  # nor capture Eigen
    mimic_precompile(${target} gtest/gtest.h gmock/gmock.h opencv2/core.hpp vector string)
  else()
    mimic_precompile(${target} gtest/gtest.h gmock/gmock.h opencv2/core.hpp Eigen/Core vector string)
  endif()
  target_link_libraries(${target} PRIVATE ${arg_UNPARSED_ARGUMENTS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE ${MIMIC_TEST_DEFS}
                             MIMIC_BINARY="$<TARGET_FILE:mimic>")
  if(module STREQUAL "app" OR module STREQUAL "avatar" OR module STREQUAL "render")
    add_dependencies(${target} mimic)  # these tests also run the binary
  endif()
  if(module STREQUAL "render")
    add_dependencies(${target} default_avatar)  # the goldens render build/assets/default_head.glb
  endif()
  gtest_discover_tests(${target} PROPERTIES LABELS ${module} DISCOVERY_TIMEOUT 60)
  if(arg_GL_TESTS OR arg_WINDOW_TESTS)
    # Runs in CTest after the discovered tests are added (${target}_TESTS lists their names).
    set(script ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
    file(WRITE ${script} "foreach(t IN LISTS ${target}_TESTS)\n")
    foreach(kind GL WINDOW)
      string(TOLOWER ${kind} label)
      if(arg_${kind}_TESTS)
        file(APPEND ${script}
             "  if(t MATCHES [==[${arg_${kind}_TESTS}]==])\n"
             "    set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${module};${label}\")\n"
             "  endif()\n")
      endif()
    endforeach()
    file(APPEND ${script} "endforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${script})
  endif()
endfunction()
mimic_module_tests(core mimic::core)
mimic_module_tests(capture mimic::capture)
mimic_module_tests(analysis mimic::analysis)
mimic_module_tests(avatar mimic::avatar mimic::avatar_learning)
# The avatar's motion runtime alone: a binary that links mimic::avatar_motion and nothing of the
# learning code or the rest of src/avatar, and runs the shipped dynamics; plus a check that no
# runtime source includes a learning header.
mimic_module_tests(avatar_motion mimic::avatar_motion)
add_test(NAME Layout.AvatarMotionIncludesNoLearning
         COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_SOURCE_DIR}/src/avatar/motion
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/avatar_motion/no_learning_includes.cmake)
set_tests_properties(Layout.AvatarMotionIncludesNoLearning PROPERTIES LABELS avatar_motion)
# render: everything but the CPU-only composer and AvatarPreview (a contact-sheet writer for
# people, skipped unless MIMIC_RENDER_PREVIEW is set); app: the render_test_support.h fixture's
# tests and the replays that check the rendered avatar panel.
mimic_module_tests(render mimic::render GL_TESTS "^(GlTest|GlContext|DefaultHeadRender|HeadlessReplay|LandmarkFinder|AvatarCorrespondence)\\."
                   WINDOW_TESTS "^GlWindow\\.")
mimic_module_tests(app mimic_app dlib::dlib  # dlib: tests compare with dlib run directly
                   GL_TESTS "^(AvatarDriverTest\\.|AvatarDriveFranck\\.|AvatarDrive\\.EmotionMorph|AvatarMouthFranck\\.|RenderedHeadPoseTest\\.|ReplaySmile\\.ComposedViewShowsTheCameraLeftAndTheAvatarRight$|Replay\\.SameSeedSameVideoAndAvatarMovesWithTheFace$)"
                   WINDOW_TESTS "^Cli\\.WindowReplayRunsUnderADisplay$")
# The VMC sink's tests receive its bundles with a liblo server.
target_link_libraries(mimic_tests_app PRIVATE PkgConfig::LIBLO)
# The CI skip policy of scripts/test (scripts/check-skips) on hand-written ctest logs.
add_test(NAME Scripts.CheckSkips COMMAND bash ${CMAKE_SOURCE_DIR}/tests/scripts/check_skips_test.sh)
set_tests_properties(Scripts.CheckSkips PROPERTIES LABELS scripts)
# The meshopt decoding test compares with libmeshoptimizer called directly.
find_package(meshoptimizer REQUIRED)
target_link_libraries(mimic_tests_avatar PRIVATE meshoptimizer::meshoptimizer)
# The loader and retargeter tests read the default avatar that the build writes.
add_dependencies(mimic_tests_avatar default_avatar)
# The fake V4L2 camera (tests/fake_v4l2): an LD_PRELOAD shim that plays a recording into the
# real V4l2Source code, and the tests that run under it (label fakecam). In an ASan tree they
# preload the ASan runtime before the shim: scripts/test's ASan run builds and runs
# mimic_tests_fakecam (not the live tests: they need the ASan mimic binary).
add_library(fake_v4l2 SHARED fake_v4l2/fake_v4l2.cpp fake_v4l2/fake_v4l2_media.cpp)
set_target_properties(fake_v4l2 PROPERTIES CXX_VISIBILITY_PRESET hidden)  # exports: MIMIC_EXPORT
target_link_libraries(fake_v4l2 PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
                      Threads::Threads ${CMAKE_DL_LIBS})
set(fake_v4l2_preload "$<TARGET_FILE:fake_v4l2>")
if((MIMIC_ASAN OR MIMIC_TSAN) AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # gcc links the sanitizer runtime dynamically: an ASan process needs it first in its initial
  # library list (TSan alike). clang links it statically into each executable, so the shim alone
  # is preloaded.
  if(MIMIC_ASAN)
    set(san_runtime libasan.so)
  else()
    set(san_runtime libtsan.so)
  endif()
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${san_runtime}
                  OUTPUT_VARIABLE san_runtime_path OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(fake_v4l2_preload "${san_runtime_path}:${fake_v4l2_preload}")
endif()
# mimic_tests_fakecam: V4l2Source itself; mimic_tests_fakecam_live: the mimic binary.
function(mimic_fakecam_tests target source)
  add_executable(${target} fake_v4l2/${source})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE mimic::capture opencv_videoio GTest::gtest
                        GTest::gtest_main ${CMAKE_DL_LIBS})
  target_compile_definitions(${target} PRIVATE ${MIMIC_TEST_DEFS} MIMIC_BINARY="$<TARGET_FILE:mimic>"
                             MIMIC_FAKE_V4L2_LIB="$<TARGET_FILE:fake_v4l2>")
  add_dependencies(${target} fake_v4l2)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fakecam TIMEOUT 120
                       ENVIRONMENT "LD_PRELOAD=${fake_v4l2_preload}")
endfunction()
mimic_fakecam_tests(mimic_tests_fakecam fake_camera_test.cpp)
mimic_fakecam_tests(mimic_tests_fakecam_live fake_camera_live_test.cpp)
add_dependencies(mimic_tests_fakecam_live mimic)
