# `cpack -G DEB` in the build directory (scripts/package-deb.sh): one Debian
# package, catra_<version>_<arch>.deb, of everything `cmake --install` puts in
# place (the binary, the libraries, headers and CMake package, the Python
# bindings), under /usr. Its runtime dependencies come from dpkg-shlibdeps
# (the shared libraries the binaries link: OpenImageIO, Ceres, GLFW, ...);
# the Python bindings add python3 and python3-numpy, and a project building
# against the headers needs the -dev packages named under Recommends.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME catra)
set(CPACK_PACKAGE_VENDOR "catra developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "interactive cataract mapping with light-field displays and an adaptive psychophysics planner")
set(CPACK_PACKAGE_DESCRIPTION
    "catra maps a person's cataract (opacity, light loss, contrast, scatter) from their answers\n to stimuli drawn on a near-eye light-field display, with a Bayesian planner choosing each\n question; it simulates observers and whole studies, and renders how the measured eye sees.")
set(CPACK_PACKAGE_CONTACT "catra developers <catra@localhost>")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
if(DEFINED CATRA_PYTHON_MINOR)
  # The extension is built for one Python minor version (its ABI).
  math(EXPR _catra_next_minor "${CATRA_PYTHON_MINOR} + 1")
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= 3.${CATRA_PYTHON_MINOR}), python3 (<< 3.${_catra_next_minor}), python3-numpy")
endif()
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libeigen3-dev, libboost-dev, libglm-dev, libtomlplusplus-dev, nlohmann-json3-dev, libssl-dev, libsqlite3-dev, libopenimageio-dev")
# The package version is that of the build, `git describe` at packaging
# time (cmake/package_version.cmake), in Debian's syntax: 0.1.0+g8f04db1.
set(CPACK_PROJECT_CONFIG_FILE "${CMAKE_BINARY_DIR}/catra_cpack_options.cmake")
configure_file("${CMAKE_SOURCE_DIR}/cmake/package_version.cmake.in" "${CMAKE_BINARY_DIR}/catra_cpack_options.cmake" @ONLY)
include(CPack)
