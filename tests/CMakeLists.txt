# One GoogleTest executable per layer (docs/architecture.md, "Tests"), each
# built from that layer's test folder and linking only the targets it tests,
# so it sees only their include roots: tests/planner/ sees planner/ and
# engine/base/ and nothing else. ctest labels each test with its layer
# (`ctest -L planner`) and the long ones listed in slow_tests.txt with `slow`.
include(GoogleTest)

# Helpers shared by the tests above the planner (temporary folders, running the
# catra binary, the example eyes). Its include root holds tests/.
catra_library(catra_test_support tests
  SOURCES test_support.cpp
  DEPS catra_base GTest::gtest)
target_compile_definitions(catra_test_support PUBLIC
  CATRA_BINARY="$<TARGET_FILE:catra>"
  CATRA_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  CATRA_FIXTURE_ROOT="${CMAKE_CURRENT_BINARY_DIR}/test-fixtures"
  CATRA_DOCS_DIR="${CMAKE_SOURCE_DIR}/docs")
add_dependencies(catra_test_support catra)

# catra_test_executable(LAYER DIRS folder... DEPS target...)
function(catra_test_executable layer)
  cmake_parse_arguments(ARG "" "" "DIRS;DEPS" ${ARGN})
  set(sources)
  foreach(dir IN LISTS ARG_DIRS)
    file(GLOB_RECURSE found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
    list(APPEND sources ${found})
  endforeach()
  set(exe catra_${layer}_tests)
  add_executable(${exe} ${sources})
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS} GTest::gtest_main)
  target_compile_options(${exe} PRIVATE ${CATRA_WARNINGS})
  gtest_discover_tests(${exe} PROPERTIES LABELS ${layer} DISCOVERY_TIMEOUT 60)
endfunction()

catra_test_executable(planner DIRS planner DEPS catra_planner)
catra_test_executable(engine DIRS engine
  DEPS catra_engine_session catra_engine_maps catra_engine_procedures catra_observers
       catra_display_layout catra_test_support OpenImageIO::OpenImageIO SQLite::SQLite3
       nlohmann_json::nlohmann_json)
catra_test_executable(observers DIRS observers DEPS catra_observers catra_test_support OpenImageIO::OpenImageIO)
catra_test_executable(display DIRS display
  DEPS catra_display_layout catra_display_presenters catra_display_calibration
       catra_engine_session catra_observers catra_test_support
       OpenImageIO::OpenImageIO SQLite::SQLite3 nlohmann_json::nlohmann_json)
catra_test_executable(render DIRS render DEPS catra_render catra_test_support)
catra_test_executable(report DIRS report DEPS catra_report catra_test_support)
catra_test_executable(studies DIRS studies DEPS catra_studies catra_test_support)
catra_test_executable(apps DIRS apps
  DEPS catra_display_layout catra_engine_session catra_test_support
       OpenImageIO::OpenImageIO SQLite::SQLite3 nlohmann_json::nlohmann_json)

# The label `slow` for the tests of slow_tests.txt, and `plain_only` for those
# of them marked so there: the sanitizer stage of CI leaves those out
# (scripts/sanitize.sh; --full runs them too). ctest reads this file after
# the discovered tests' own (TEST_INCLUDE_FILES run in order), so the tests
# exist when it sets their labels. (gtest_discover_tests cannot pass a list of
# labels through to the tests it discovers, and set_property(TEST) does not
# work in ctest's scripts; set_tests_properties does.) Tests that are not
# discovered (add_test below) get their labels where they are added.
# Each line: LAYER Suite.Name SECONDS [plain-only] [# why]. SECONDS (the
# plain stage's time on 2 cores) is also the test's COST, so that ctest
# starts the long tests first even on a clean clone, which has no cost data.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/slow_tests.txt catra_slow_tests REGEX "^[a-z]+ [A-Za-z]")
set(catra_slow_script "")
foreach(line IN LISTS catra_slow_tests)
  string(REGEX REPLACE "#.*$" "" fields "${line}")
  string(STRIP "${fields}" fields)
  string(REGEX REPLACE " +" ";" fields "${fields}")
  list(LENGTH fields count)
  if(count LESS 3 OR count GREATER 4)
    message(FATAL_ERROR "tests/slow_tests.txt: '${line}': expected LAYER Suite.Name SECONDS [plain-only]")
  endif()
  list(GET fields 0 layer)
  list(GET fields 1 name)
  list(GET fields 2 seconds)
  if(NOT seconds MATCHES "^[0-9]+(\\.[0-9]+)?$")
    message(FATAL_ERROR "tests/slow_tests.txt: '${line}': the third field is the test's time in seconds")
  endif()
  set(labels "${layer};slow")
  if(count EQUAL 4)
    list(GET fields 3 mark)
    if(NOT mark STREQUAL "plain-only")
      message(FATAL_ERROR "tests/slow_tests.txt: '${line}': the fourth field may only be plain-only")
    endif()
    string(APPEND labels ";plain_only")
  endif()
  string(APPEND catra_slow_script
         "set_tests_properties([==[${name}]==] PROPERTIES LABELS \"${labels}\" COST ${seconds})\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/slow_labels.cmake "${catra_slow_script}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/slow_labels.cmake)

# An independent implementation of the truth maps, written from the spec
# alone in Python, against `catra truth` on random eyes.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME independent_truth_reference
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/independent/compare_truth.py
                   --catra $<TARGET_FILE:catra> --seed 20261214 --count 10
                   --work ${CMAKE_CURRENT_BINARY_DIR}/independent_work)
  # plain_only: under the sanitizers it would only repeat, more slowly, what
  # the truth maps' own tests (TruthMaps.*) run (tests/slow_tests.txt).
  set_tests_properties(independent_truth_reference PROPERTIES LABELS "observers;slow;plain_only" COST 27)
  # The README and docs/ link only into the repository.
  add_test(NAME Docs.LinksStayInTheRepository
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_links.py ${CMAKE_SOURCE_DIR})
  set_tests_properties(Docs.LinksStayInTheRepository PROPERTIES LABELS docs)
  # The example command lines of the README and docs/ name real subcommands and options.
  add_test(NAME Docs.ExampleCommandLinesNameRealOptions
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_commands.py ${CMAKE_SOURCE_DIR} $<TARGET_FILE:catra>)
  set_tests_properties(Docs.ExampleCommandLinesNameRealOptions PROPERTIES LABELS docs)
  # The generated sections of docs/evaluation.md and docs/cli.md are replaced in one place (scripts/readme_markers.py).
  add_test(NAME Scripts.ReadmeMarkersReplaceOneSectionOrNothing
           COMMAND ${Python3_EXECUTABLE} -m unittest -v test_readme_markers
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Scripts.ReadmeMarkersReplaceOneSectionOrNothing PROPERTIES
    LABELS docs ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()

# An installed catra: `cmake --install` into a fresh prefix, then a project
# of its own builds against find_package(catra) and runs (tests/install/).
# Not in the sanitizer build, whose static libraries need the sanitizer
# runtimes at every link.
if(NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  add_test(NAME Install.AConsumerBuildsAgainstTheInstalledPackage
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/install_work "$<IF:$<TARGET_EXISTS:catra_python_planner>,python,no-python>")
  set_tests_properties(Install.AConsumerBuildsAgainstTheInstalledPackage PROPERTIES LABELS "apps;slow" COST 9)
endif()

# The Python bindings (python/) against Debian's questplus, from the build
# tree: Watson's five examples trial by trial, the low-level API, errors.
if(TARGET catra_python_planner)
  add_test(NAME Python.BindingsReplayWatsonsExamplesAsQuestplusDoes
           COMMAND /usr/bin/python3 -W ignore::DeprecationWarning -m unittest -v test_bindings
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.BindingsReplayWatsonsExamplesAsQuestplusDoes PROPERTIES
    LABELS "planner;slow" COST 11
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CATRA_GOLDEN_QUEST=${CMAKE_CURRENT_SOURCE_DIR}/golden/quest;PYTHONDONTWRITEBYTECODE=1")
  # The PsychoPy-style example (examples/python/) runs with its simulated
  # observer (threshold -22 dB) and lands near it after 40 trials.
  add_test(NAME Python.TheExampleExperimentRunsSimulated
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/examples/python/psychopy_contrast_threshold.py
                   --trials 40 --true-threshold -22)
  set_tests_properties(Python.TheExampleExperimentRunsSimulated PROPERTIES
    LABELS planner
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
    PASS_REGULAR_EXPRESSION "threshold -2[0-4]\\.[0-9] dB \\(SD [0-9.]+\\), slope")
endif()

# Benchmarks (Google Benchmark): speed is measured here, never asserted in tests.
add_executable(catra_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/truth_bench.cpp)
target_link_libraries(catra_bench PRIVATE catra_studies catra_engine_session catra_observers catra_display_layout benchmark::benchmark)
target_compile_options(catra_bench PRIVATE ${CATRA_WARNINGS})
add_executable(catra_quest_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/quest_bench.cpp)
target_link_libraries(catra_quest_bench PRIVATE catra_planner benchmark::benchmark)
target_compile_options(catra_quest_bench PRIVATE ${CATRA_WARNINGS})

# The bayes planner's time per question (issue 5: p95 goals per lattice).
add_executable(catra_bayes_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/bayes_bench.cpp)
target_link_libraries(catra_bayes_bench PRIVATE catra_engine_procedures catra_observers catra_display_layout benchmark::benchmark)
target_compile_definitions(catra_bayes_bench PRIVATE CATRA_EYES_DIR="${CMAKE_SOURCE_DIR}/tests/golden/eyes")
target_compile_options(catra_bayes_bench PRIVATE ${CATRA_WARNINGS})

# The display layer per stimulus: shown (direct mode), frames, decode, offscreen GL.
add_executable(catra_display_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/display_bench.cpp)
target_link_libraries(catra_display_bench PRIVATE catra_display_layout catra_display_presenters benchmark::benchmark)
target_compile_options(catra_display_bench PRIVATE ${CATRA_WARNINGS})
add_subdirectory(fuzz)
add_subdirectory(layering)

# The renderer: a 1080p scene with 8 depth layers (issue 14: aim <= 1 s on 2 cores).
add_executable(catra_render_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/render_bench.cpp)
target_link_libraries(catra_render_bench PRIVATE catra_render benchmark::benchmark)
target_compile_options(catra_render_bench PRIVATE ${CATRA_WARNINGS})
