cmake_minimum_required(VERSION 3.25)
project(catra VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

include(cmake/dependencies.cmake)
include(cmake/catra_library.cmake)

add_subdirectory(planner)
add_subdirectory(engine)
add_subdirectory(observers)
add_subdirectory(display)
add_subdirectory(studies)
add_subdirectory(apps)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
