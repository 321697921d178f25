catra_library(catra_display_calibration display/calibration
  SOURCES calibration.cpp photometer_readings.cpp
  DEPS catra_engine_core catra_engine_optics
  PRIVATE_DEPS Ceres::ceres)
