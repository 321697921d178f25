# All GoogleTest files under tests/ (mirroring the source tree) build into one
# executable; ctest sees each test by name.
include(GoogleTest)
file(GLOB_RECURSE CATRA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(catra_tests ${CATRA_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp)
target_include_directories(catra_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(catra_tests PRIVATE
  catra_engine_session catra_engine_maps catra_engine_procedures catra_observers catra_display catra_planner
  OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json SQLite::SQLite3 GTest::gtest_main)
target_compile_options(catra_tests PRIVATE ${CATRA_WARNINGS})
target_compile_definitions(catra_tests PRIVATE
  CATRA_BINARY="$<TARGET_FILE:catra>"
  CATRA_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/golden")
add_dependencies(catra_tests catra)
gtest_discover_tests(catra_tests DISCOVERY_TIMEOUT 60)

# An independent implementation of the truth maps, written from the spec
# alone in Python, against `catra truth` on random eyes.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME independent_truth_reference
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/independent/compare_truth.py
                   --catra $<TARGET_FILE:catra> --seed 20261214 --count 10
                   --work ${CMAKE_CURRENT_BINARY_DIR}/independent_work)
endif()

# Benchmarks (Google Benchmark): speed is measured here, never asserted in tests.
add_executable(catra_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/truth_bench.cpp)
target_link_libraries(catra_bench PRIVATE catra_studies catra_engine_session catra_observers catra_display benchmark::benchmark)
target_compile_options(catra_bench PRIVATE ${CATRA_WARNINGS})
target_link_libraries(catra_tests PRIVATE catra_studies)
add_executable(catra_quest_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/quest_bench.cpp)
target_link_libraries(catra_quest_bench PRIVATE catra_planner benchmark::benchmark)
target_compile_options(catra_quest_bench PRIVATE ${CATRA_WARNINGS})

# The bayes planner's time per question (issue 5: p95 goals per lattice).
add_executable(catra_bayes_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/bayes_bench.cpp)
target_link_libraries(catra_bayes_bench PRIVATE catra_engine_procedures catra_observers catra_display benchmark::benchmark)
target_compile_definitions(catra_bayes_bench PRIVATE CATRA_EYES_DIR="${CMAKE_SOURCE_DIR}/tests/golden/eyes")
target_compile_options(catra_bayes_bench PRIVATE ${CATRA_WARNINGS})

# The display layer per stimulus: shown (direct mode), frames, decode, offscreen GL.
add_executable(catra_display_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/display_bench.cpp)
target_link_libraries(catra_display_bench PRIVATE catra_display benchmark::benchmark)
target_compile_options(catra_display_bench PRIVATE ${CATRA_WARNINGS})
add_subdirectory(fuzz)
