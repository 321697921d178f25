catra_library(catra_observers observers
  SOURCES eye_file.cpp eye_toml.cpp region_shapes.cpp lens_field.cpp truth_maps.cpp standard_observer.cpp camera_observer.cpp
  DEPS catra_engine_core catra_engine_optics tomlplusplus::tomlplusplus
  PRIVATE_DEPS OpenImageIO::OpenImageIO)
