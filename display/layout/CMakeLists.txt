catra_library(catra_display_layout display/layout
  SOURCES stimulus_layout.cpp
          direct_display.cpp
          frame_decoder.cpp
          stimulus_report.cpp
          text_frames.cpp
          frame_images.cpp
  DEPS catra_engine_core catra_engine_optics
  PRIVATE_DEPS OpenImageIO::OpenImageIO)
