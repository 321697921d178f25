add_executable(catra main.cpp screen_command.cpp truth_command.cpp score_command.cpp study_command.cpp quest_command.cpp quest_spec.cpp calibrate_command.cpp display_command.cpp subject_id.cpp export_command.cpp render_command.cpp report_command.cpp output_paths.cpp)
target_include_directories(catra PRIVATE ${CMAKE_BINARY_DIR}/include_roots/apps)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/include_roots/apps)
if(NOT EXISTS ${CMAKE_BINARY_DIR}/include_roots/apps/apps)
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/apps ${CMAKE_BINARY_DIR}/include_roots/apps/apps SYMBOLIC)
endif()
target_link_libraries(catra PRIVATE catra_studies catra_engine_session catra_engine_maps catra_observers catra_display_layout catra_display_presenters catra_display_calibration catra_render catra_report catra_planner nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_options(catra PRIVATE ${CATRA_WARNINGS})
# catra report finds the example night-driving scene in the source tree it
# was built from when it is not installed beside the binary.
target_compile_definitions(catra PRIVATE CATRA_SOURCE_SCENES_DIR="${CMAKE_SOURCE_DIR}/examples/scenes")
