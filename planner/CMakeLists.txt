catra_library(catra_planner planner
  SOURCES staircase.cpp
  DEPS Eigen3::Eigen Boost::headers)
