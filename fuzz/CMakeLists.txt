# libFuzzer targets (MIMIC_FUZZ=ON, clang): each feeds its input to one of mimic's file readers.
# scripts/test runs each for a bounded time on a copy of its seed corpus (fuzz/corpus/<name>/).
# Built in their own tree (scripts/test: build-fuzz, -DMIMIC_FUZZ=ON -DMIMIC_BUILD_TESTS=OFF), not in
# the gcc ASan test tree: clang 16's ASan runtime aborts at start-up in mimic_tests_analysis
# ("CHECK failed: asan_posix.cpp:125 tsd_key_inited", freeing a dlerror string while installing
# its interceptors), so the tests stay on gcc's ASan.
set(MIMIC_FUZZ_TARGETS fuzz_config fuzz_person_model fuzz_dynamics fuzz_trace fuzz_session fuzz_gltf
    fuzz_fit_trace fuzz_landmark_file)
set(fuzz_config_LIBS mimic::core)
set(fuzz_person_model_LIBS mimic::analysis)
set(fuzz_dynamics_LIBS mimic::avatar)
set(fuzz_session_LIBS mimic::capture)
set(fuzz_trace_LIBS mimic::avatar_learning)
set(fuzz_gltf_LIBS mimic::avatar)
set(fuzz_fit_trace_LIBS mimic::analysis)
set(fuzz_landmark_file_LIBS mimic::avatar)
foreach(name IN LISTS MIMIC_FUZZ_TARGETS)
  add_executable(${name} ${name}.cpp fuzz_support.cpp)
  target_link_libraries(${name} PRIVATE ${${name}_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(mimic_fuzzers DEPENDS ${MIMIC_FUZZ_TARGETS})
