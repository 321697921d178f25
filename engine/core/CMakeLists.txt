catra_library(catra_engine_core engine/core
  SOURCES rng.cpp config_table.cpp task.cpp atomic_file.cpp digest.cpp
  DEPS catra_base Boost::headers glm::glm tomlplusplus::tomlplusplus
  PRIVATE_DEPS OpenSSL::Crypto)
target_compile_definitions(catra_engine_core PUBLIC GLM_FORCE_XYZW_ONLY)
