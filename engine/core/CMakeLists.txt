# The version source is generated at every build (cmake/version.cmake) from
# `git describe`; it is rewritten only when the version changes.
set(catra_version_cpp "${CMAKE_BINARY_DIR}/generated/version.cpp")
add_custom_target(catra_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${catra_version_cpp}
          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${catra_version_cpp}
  COMMENT "catra version from git describe")
catra_library(catra_engine_core engine/core
  SOURCES rng.cpp config_table.cpp task.cpp atomic_file.cpp digest.cpp ${catra_version_cpp}
  DEPS catra_base Boost::headers glm::glm tomlplusplus::tomlplusplus
  PRIVATE_DEPS OpenSSL::Crypto)
add_dependencies(catra_engine_core catra_version)
target_compile_definitions(catra_engine_core PUBLIC GLM_FORCE_XYZW_ONLY)
