catra_library(catra_display display
  SOURCES direct_display.cpp
  DEPS catra_engine_core catra_engine_optics)
