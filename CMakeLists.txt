cmake_minimum_required(VERSION 3.25)
project(mimic VERSION 0.1.0 LANGUAGES CXX)

# C++23 for std::expected (GCC 12 ships it); boundaries return expected-style results.
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(MIMIC_BUILD_TESTS "Build the test suite" ON)
option(MIMIC_BUILD_BENCH "Build the benchmarks" ON)
option(MIMIC_TSAN "Build with ThreadSanitizer" OFF)
option(MIMIC_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets (fuzz/); needs clang. Everything is built with ASan+UBSan and libFuzzer's
# coverage instrumentation (fuzzer-no-link); -O1 and line tables only: the fuzz tree compiles
# about 40% faster than at -O2 -g and its reports still name files and lines.
option(MIMIC_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(MIMIC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MIMIC_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-16), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only -DNDEBUG")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MIMIC_ASAN)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# clang 16-18 implement what libstdc++ 12's <expected> needs (P0848) but still announce
# __cpp_concepts 201907, for which that header hides std::expected: announce 202002.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS -std=c++2b)
  check_cxx_source_compiles("#include <expected>\nint main() { std::expected<int, int> e{1}; return *e; }"
                            MIMIC_HAVE_STD_EXPECTED)
  if(NOT MIMIC_HAVE_STD_EXPECTED)
    add_compile_options(-D__cpp_concepts=202002L -Wno-macro-redefined)
  endif()
  unset(CMAKE_REQUIRED_FLAGS)
endif()
if(MIMIC_TSAN)
  add_compile_options(-fsanitize=thread)
  add_link_options(-fsanitize=thread)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Debug info (MIMIC_DEBUG_INFO, line tables by default) and precompiled headers (MIMIC_PCH).
include(${CMAKE_SOURCE_DIR}/cmake/MimicBuild.cmake)

# All dependencies come from Debian packages (see scripts/setup).
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(dlib REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)  # EGL: headless contexts without X
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(V4L2 REQUIRED IMPORTED_TARGET libv4l2)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)  # OSC for --vmc (Debian liblo-dev)

# Paths the tests and tools use to reach shared data; overridable for odd layouts.
set(MIMIC_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Shared recordings/avatars folder")
set(MIMIC_DLIB_MODEL "/usr/share/dlib/shape_predictor_68_face_landmarks.dat" CACHE FILEPATH
    "dlib 68-point shape predictor (Debian libdlib-data)")

add_subdirectory(src/core)
add_subdirectory(src/capture)
add_subdirectory(src/analysis)
add_subdirectory(src/avatar)
add_subdirectory(tools)  # generators run by the build (the default avatar)
add_subdirectory(src/render)
add_subdirectory(src/app)

if(MIMIC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(MIMIC_FUZZ)
  add_subdirectory(fuzz)
endif()
if(MIMIC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
