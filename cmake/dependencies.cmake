# Every dependency comes from Debian 12's packages (scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(Ceres 2.1 REQUIRED)  # display/calibration.cpp only (slow to compile: kept out of headers)
find_package(glm REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)  # engine/core/digest.cpp: SHA-256, HMAC
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)  # render/: its own worker threads

# Debian's OpenImageIO config names /usr/include/opencv4, which does not exist
# (../shared/notes/toolchain.md): drop it so the generate step succeeds.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_inc)
  list(FILTER _oiio_inc EXCLUDE REGEX "opencv4")
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc}")
endif()

# The presenters (display/): GLFW windows and libglvnd's GL and EGL
# (../shared/notes/toolchain.md). GLVND names libOpenGL and libEGL apart
# from libGL, which the presenters do not need.
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
