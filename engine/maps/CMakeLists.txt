catra_library(catra_engine_maps engine/maps
  SOURCES maps_json.cpp map_picture.cpp map_images.cpp score.cpp
  DEPS catra_engine_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS OpenImageIO::OpenImageIO)
