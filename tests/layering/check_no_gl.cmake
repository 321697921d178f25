# cmake -DREADELF=... -DBINARY=... -DCONTROL=... -P check_no_gl.cmake
# Fails if BINARY needs a GL, EGL or GLFW library (readelf -d, NEEDED), and
# also if CONTROL (the catra command, which shows windows) does not: that
# shows the check can see such a dependency at all.
set(gl_libs "libOpenGL|libEGL|libGLX|libGL\\.|libglfw")
foreach(which BINARY CONTROL)
  execute_process(COMMAND ${READELF} -d ${${which}} OUTPUT_VARIABLE dynamic RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "readelf -d ${${which}} failed (${rc})")
  endif()
  string(REGEX MATCHALL "NEEDED[^\n]*(${gl_libs})[^\n]*" needed "${dynamic}")
  if(which STREQUAL "BINARY" AND needed)
    message(FATAL_ERROR "${BINARY} links OpenGL: ${needed}")
  elseif(which STREQUAL "CONTROL" AND NOT needed)
    message(FATAL_ERROR "${CONTROL} needs no GL library either: the check sees nothing")
  endif()
endforeach()
message(STATUS "${BINARY} needs no GL, EGL or GLFW library")
