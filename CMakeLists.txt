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
if(MIMIC_TSAN)
  add_compile_options(-fsanitize=thread -g)
  add_link_options(-fsanitize=thread)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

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
if(MIMIC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
