set(_maps_sources maps_json.cpp score.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/map_images.cpp)
  list(APPEND _maps_sources map_images.cpp)
endif()
catra_library(catra_engine_maps engine/maps
  SOURCES ${_maps_sources}
  DEPS catra_engine_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS OpenImageIO::OpenImageIO)
