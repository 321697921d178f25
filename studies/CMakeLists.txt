catra_library(catra_studies studies
  SOURCES cohort.cpp study_file.cpp study_runner.cpp analyses.cpp statistics.cpp charts.cpp csv_table.cpp session_export.cpp
  DEPS catra_engine_session catra_engine_maps catra_engine_procedures catra_observers catra_display_layout
       nlohmann_json::nlohmann_json Boost::headers)
# Across machines a study runs under MPI (Open MPI from Debian); without it,
# the same binary runs as one rank.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(catra_studies PUBLIC MPI::MPI_CXX)
  target_compile_definitions(catra_studies PUBLIC CATRA_WITH_MPI)
endif()
