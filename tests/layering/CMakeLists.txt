# The build refuses a file that includes a folder its target may not use
# (docs/architecture.md, "Who may use whom"). Each probe is a file of an
# object library built only by its test; the test passes when the compiler
# says it cannot find the forbidden header. The control probe must build.
# The probes build in this build tree one at a time (RESOURCE_LOCK).
function(catra_layering_probe test_name source links header)
  string(MAKE_C_IDENTIFIER "catra_probe_${test_name}" target)
  add_library(${target} OBJECT EXCLUDE_FROM_ALL ${source})
  target_link_libraries(${target} PRIVATE ${links})
  add_test(NAME Layering.${test_name}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${target})
  set_tests_properties(Layering.${test_name} PROPERTIES LABELS layering RESOURCE_LOCK catra_build_tree)
  if(header)
    # GCC: "fatal error: H: No such file or directory"; clang: "'H' file not found".
    set_tests_properties(Layering.${test_name} PROPERTIES
      PASS_REGULAR_EXPRESSION "${header}: No such file or directory|'${header}' file not found")
  endif()
endfunction()

catra_layering_probe(ObserversCannotIncludeThePlanner
  observers_includes_planner.cpp catra_observers "planner/grid_posterior.h")
catra_layering_probe(PlannerCannotIncludeTheEngine
  planner_includes_engine.cpp catra_planner "engine/core/rng.h")
catra_layering_probe(StudiesCannotIncludeThePresenters
  studies_includes_presenters.cpp catra_studies "display/presenters/offscreen_presenter.h")
catra_layering_probe(ObserversIncludeWhatTheyMay
  observers_includes_what_it_may.cpp catra_observers "")

# The studies link no OpenGL: their test executable needs no GL library.
find_program(CATRA_READELF readelf)
if(CATRA_READELF)
  add_test(NAME Layering.StudiesLinkNoOpenGl
           COMMAND ${CMAKE_COMMAND} -DREADELF=${CATRA_READELF}
                   -DBINARY=$<TARGET_FILE:catra_studies_tests> -DCONTROL=$<TARGET_FILE:catra>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_gl.cmake)
  set_tests_properties(Layering.StudiesLinkNoOpenGl PROPERTIES LABELS layering)
endif()
