# Build-time settings shared by every target: debug info and precompiled headers (issue #26:
# a fresh clone builds what the demo runs in minutes, and CI's trees compile faster).

# Debug info of the RelWithDebInfo build (and of the sanitizer trees): "line" (-g1: backtraces
# and sanitizer reports name files and lines; the default), "full" (-g: variables in gdb) or
# "none" (-g0). Appended after the build type's own -g, so it wins.
set(MIMIC_DEBUG_INFO "line" CACHE STRING "Debug info: line (-g1), full (-g) or none (-g0)")
set_property(CACHE MIMIC_DEBUG_INFO PROPERTY STRINGS line full none)
if(MIMIC_DEBUG_INFO STREQUAL "line")
  add_compile_options(-g1)
elseif(MIMIC_DEBUG_INFO STREQUAL "none")
  add_compile_options(-g0)
elseif(NOT MIMIC_DEBUG_INFO STREQUAL "full")
  message(FATAL_ERROR "MIMIC_DEBUG_INFO must be line, full or none, not '${MIMIC_DEBUG_INFO}'")
endif()

# Precompiled headers: the third-party headers most of a target's units parse (Eigen, OpenCV,
# CLI11, nlohmann-json, spdlog, GoogleTest) are parsed once per target instead of once per unit.
# MIMIC_PCH=OFF builds without them: a unit that forgot an include then fails to compile (the
# fuzz tree is built that way, so CI keeps the includes honest).
option(MIMIC_PCH "Precompile the heavy third-party headers of each target" ON)
# mimic_precompile(target header...): the headers, as <...> includes, for the target's C++ units.
function(mimic_precompile target)
  if(MIMIC_PCH)
    list(TRANSFORM ARGN PREPEND "<")
    list(TRANSFORM ARGN APPEND ">")
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# Unity batches: CMake compiles each target's units MIMIC_UNITY_BATCH at a time as one unit, so
# the Eigen, OpenCV and CLI11 code they share is instantiated and optimised once per batch instead
# of once per file (on the 2-core machine the demo's targets build in about half the CPU time).
# MIMIC_UNITY=OFF compiles file by file (the fuzz tree does: a file's own includes are checked).
option(MIMIC_UNITY "Compile each target's units in unity batches" ON)
set(MIMIC_UNITY_BATCH 8 CACHE STRING "Units per unity batch (MIMIC_UNITY)")
if(MIMIC_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${MIMIC_UNITY_BATCH})
endif()
