catra_library(catra_planner planner
  SOURCES staircase.cpp psychometric.cpp grid_posterior.cpp stopping_rules.cpp gaussian_field.cpp acquisition/look_ahead.cpp
  DEPS catra_base Eigen3::Eigen Boost::headers)
