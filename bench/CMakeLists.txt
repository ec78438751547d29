# Compiled file by file (no unity batches, cmake/MimicBuild.cmake): the benchmark files
# keep same-named helpers in their anonymous namespaces; the precompiled headers still apply.
set(CMAKE_UNITY_BUILD OFF)
file(GLOB MIMIC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mimic_bench ${MIMIC_BENCH_SOURCES})
mimic_precompile(mimic_bench benchmark/benchmark.h opencv2/core.hpp Eigen/Core vector string)
target_link_libraries(mimic_bench PRIVATE mimic_app benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(mimic_bench PRIVATE MIMIC_SHARED_DIR="${MIMIC_SHARED_DIR}")
