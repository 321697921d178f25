cmake_minimum_required(VERSION 3.25)
project(catra VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Build type Sanitize: AddressSanitizer + UndefinedBehaviorSanitizer, every
# finding fatal (-fno-sanitize-recover), -O2 so that the suite runs in CI's
# time (at -O1 the Eigen-heavy planner made the suite 2.4 times slower than
# the release build's; scripts/sanitize.sh, docs/reliability.md).
# -gline-tables-only: a sanitizer's report needs file and line in its stack
# traces, not the variables' debug information, which made the objects 1.8
# times larger and each compile about an eighth slower.
# CATRA_TSAN=ON instead builds ThreadSanitizer (the two cannot share a binary).
option(CATRA_TSAN "build type Sanitize with ThreadSanitizer instead of ASan+UBSan" OFF)
if(CATRA_TSAN)
  set(catra_sanitize_flags "-fsanitize=thread")
else()
  set(catra_sanitize_flags "-fsanitize=address,undefined -fno-sanitize-recover=all")
endif()
set(CMAKE_CXX_FLAGS_SANITIZE "-O2 -gline-tables-only -fno-omit-frame-pointer ${catra_sanitize_flags}")
set(CMAKE_C_FLAGS_SANITIZE "${CMAKE_CXX_FLAGS_SANITIZE}")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "${catra_sanitize_flags}")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "${catra_sanitize_flags}")

# CATRA_FUZZ=ON (clang only; scripts/fuzz.sh): tests/fuzz/ builds the
# libFuzzer harnesses beside their replay drivers, and the code they fuzz
# carries libFuzzer's coverage instrumentation (-fsanitize=fuzzer-no-link).
# Use it with build type Sanitize. The instrumentation goes only where the
# harnesses' inputs lead: the libraries that hold the parsers and what they
# read with (CATRA_FUZZ_COVERAGE_TARGETS, applied in catra_library), the
# planner's files that `catra quest`'s grid checks run
# (CATRA_FUZZ_COVERAGE_SOURCES), and the harnesses. Not in the rest (the
# strategies, the session, the renderer): its coverage guides no harness,
# and its trace-cmp callbacks, one per comparison in every loop, made the
# sanitizer stage's long sessions several times slower.
option(CATRA_FUZZ "build the libFuzzer harnesses (clang)" OFF)
if(CATRA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CATRA_FUZZ=ON needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  set(CATRA_FUZZ_COVERAGE_TARGETS catra_engine_core catra_engine_optics catra_engine_maps catra_observers
      catra_studies catra_display_calibration)
  set(CATRA_FUZZ_COVERAGE_SOURCES ${CMAKE_SOURCE_DIR}/planner/psychometric.cpp ${CMAKE_SOURCE_DIR}/planner/grid_posterior.cpp)
endif()

include(cmake/dependencies.cmake)
include(cmake/catra_library.cmake)

add_subdirectory(engine/base)
add_subdirectory(planner)
add_subdirectory(engine)
add_subdirectory(observers)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(display)
add_subdirectory(studies)
add_subdirectory(apps)
add_subdirectory(examples/scenes)
# The Python bindings (python/), not in the sanitizer and fuzzing builds: an
# instrumented extension cannot load into an uninstrumented python3.
option(CATRA_PYTHON "build the Python bindings of the planner (pybind11)" ON)
if(CATRA_PYTHON AND NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize" AND NOT CATRA_FUZZ)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)
include(cmake/package.cmake)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
