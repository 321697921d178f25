catra_library(catra_engine_optics engine/optics
  SOURCES geometry.cpp prototype.cpp transfer_curve.cpp
  DEPS catra_engine_core glm::glm)
