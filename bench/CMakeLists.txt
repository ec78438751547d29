file(GLOB MIMIC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mimic_bench ${MIMIC_BENCH_SOURCES})
target_link_libraries(mimic_bench PRIVATE mimic_app benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(mimic_bench PRIVATE MIMIC_SHARED_DIR="${MIMIC_SHARED_DIR}")
