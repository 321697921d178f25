# `cmake --install BUILD [--prefix P]`: the catra binary, the libraries of the
# planner and the engine, their headers under include/catra/ (the same
# relative paths as in the tree, so "planner/grid_posterior.h" includes the
# same way), and a CMake package: another project's
#   find_package(catra REQUIRED COMPONENTS planner)   # Eigen and Boost only
#   find_package(catra REQUIRED)                      # the planner and the engine
# gets catra::planner (QUEST+, the Gaussian field, the acquisition
# functions), catra::base and, with the engine component, catra::engine_core,
# engine_optics, engine_procedures, engine_session, engine_maps and observers.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(catra_install_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/catra")

# target folder export-name export-set
set(catra_installed
  "catra_base;engine/base;base;Planner"
  "catra_planner;planner;planner;Planner"
  "catra_engine_core;engine/core;engine_core;Engine"
  "catra_engine_optics;engine/optics;engine_optics;Engine"
  "catra_engine_procedures;engine/procedures;engine_procedures;Engine"
  "catra_engine_session;engine/session;engine_session;Engine"
  "catra_engine_maps;engine/maps;engine_maps;Engine"
  "catra_observers;observers;observers;Engine")
set(i 0)
list(LENGTH catra_installed n)
while(i LESS n)
  list(GET catra_installed ${i} target)
  math(EXPR j "${i} + 1")
  list(GET catra_installed ${j} folder)
  math(EXPR j "${i} + 2")
  list(GET catra_installed ${j} export_name)
  math(EXPR j "${i} + 3")
  list(GET catra_installed ${j} set)
  math(EXPR i "${i} + 4")
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  add_library(catra::${export_name} ALIAS ${target})
  install(TARGETS ${target} EXPORT catra${set}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(DIRECTORY "${CMAKE_SOURCE_DIR}/${folder}/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/catra/${folder}"
          COMPONENT dev FILES_MATCHING PATTERN "*.h")
endwhile()

install(TARGETS catra RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT bin)
# The example scenes (catra report's default view, catra render's examples).
install(FILES "${CMAKE_SOURCE_DIR}/examples/scenes/night-driving.exr" "${CMAKE_SOURCE_DIR}/examples/scenes/reading-chart.png"
              "${CMAKE_SOURCE_DIR}/examples/scenes/README.md"
        DESTINATION ${CMAKE_INSTALL_DATADIR}/catra/scenes COMPONENT bin)
foreach(set Planner Engine)
  install(EXPORT catra${set}Targets NAMESPACE catra:: DESTINATION ${catra_install_cmake_dir} COMPONENT dev)
endforeach()
configure_package_config_file("${CMAKE_SOURCE_DIR}/cmake/catraConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/catraConfig.cmake" INSTALL_DESTINATION ${catra_install_cmake_dir})
write_basic_package_version_file("${CMAKE_BINARY_DIR}/catraConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/catraConfig.cmake" "${CMAKE_BINARY_DIR}/catraConfigVersion.cmake"
        DESTINATION ${catra_install_cmake_dir} COMPONENT dev)
