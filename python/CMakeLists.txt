# The Python bindings of the planner (issue 15): the extension catra._planner
# (pybind11, Debian's pybind11-dev) and the pure-Python package around it
# (python/catra/: QuestPlus mirroring the questplus package). The build tree's
# build/python/ is importable as it stands (PYTHONPATH=build/python);
# `cmake --install` puts the package where Debian's python3 looks
# (lib/python3.X/dist-packages under the prefix).
#
# Debian's python3, not another one on the PATH: the module is built for one
# interpreter's ABI, and python3-questplus (the reference the tests replay
# against) is installed for Debian's.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the bindings are built for")
# Missing, they stop the configure with what to do, not CMake's search paths.
set(catra_python_missing "scripts/install-deps.sh installs them (apt: python3-dev pybind11-dev), or configure with -DCATRA_PYTHON=OFF to build catra without its Python bindings")
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_Interpreter_FOUND)
  message(FATAL_ERROR "The Python bindings are built for ${Python3_EXECUTABLE}, which is not there: ${catra_python_missing}.")
elseif(NOT Python3_Development.Module_FOUND)
  message(FATAL_ERROR "The Python bindings need the headers of ${Python3_EXECUTABLE} (Python ${Python3_VERSION}), not found: ${catra_python_missing}.")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "The Python bindings need pybind11 2.10 or newer, not found: ${catra_python_missing}.")
endif()

# The extension links the planner's static libraries: they must be
# position-independent.
set_target_properties(catra_planner PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(catra_python_dir "${CMAKE_BINARY_DIR}/python/catra")
# The version source that engine/core generates at every build (git describe).
set(catra_version_cpp "${CMAKE_BINARY_DIR}/generated/version.cpp")
set_source_files_properties(${catra_version_cpp} PROPERTIES GENERATED TRUE)
pybind11_add_module(catra_python_planner MODULE planner_module.cpp ${catra_version_cpp})
add_dependencies(catra_python_planner catra_version)
set_target_properties(catra_python_planner PROPERTIES
  OUTPUT_NAME _planner
  LIBRARY_OUTPUT_DIRECTORY "${catra_python_dir}")
target_include_directories(catra_python_planner PRIVATE $<TARGET_PROPERTY:catra_engine_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(catra_python_planner PRIVATE catra_planner)
target_compile_options(catra_python_planner PRIVATE ${CATRA_WARNINGS})

# The pure-Python files, copied next to the extension whenever they change.
set(catra_python_sources __init__.py questplus.py)
set(catra_python_copies "")
foreach(f IN LISTS catra_python_sources)
  add_custom_command(OUTPUT "${catra_python_dir}/${f}"
    COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/catra/${f}" "${catra_python_dir}/${f}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/catra/${f}")
  list(APPEND catra_python_copies "${catra_python_dir}/${f}")
endforeach()
add_custom_target(catra_python_files ALL DEPENDS ${catra_python_copies})
add_dependencies(catra_python_planner catra_python_files)

set(CATRA_PYTHON_MINOR ${Python3_VERSION_MINOR} PARENT_SCOPE)  # for cmake/package.cmake
set(CATRA_PYTHON_INSTALL_DIR "lib/python3.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python package catra, relative to the prefix")
install(TARGETS catra_python_planner LIBRARY DESTINATION "${CATRA_PYTHON_INSTALL_DIR}/catra" COMPONENT python)
foreach(f IN LISTS catra_python_sources)
  install(FILES "catra/${f}" DESTINATION "${CATRA_PYTHON_INSTALL_DIR}/catra" COMPONENT python)
endforeach()
