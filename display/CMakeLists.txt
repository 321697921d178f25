# The presenters call GL entry points directly (GL_GLEXT_PROTOTYPES) and get
# them from libglvnd's libOpenGL (OpenGL::OpenGL), which dispatches to the
# current context whether EGL (OpenGL::EGL, the offscreen presenter) or GLX
# (made by GLFW, the window presenter) made it.
catra_library(catra_display display
  SOURCES direct_display.cpp
          stimulus_layout.cpp
          frame_decoder.cpp
          key_map.cpp
          text_frames.cpp
          offscreen_display.cpp
          through_display_observer.cpp
          window_display.cpp
          human_observer.cpp
          frame_images.cpp
          stimulus_report.cpp
          photometer_readings.cpp
          calibration.cpp
          presenter_checks.cpp
          gl_renderer.cpp
          egl_context.cpp
          offscreen_presenter.cpp
          glfw_library.cpp
          glfw_keys.cpp
          window_presenter.cpp
  DEPS catra_engine_core catra_engine_optics
  PRIVATE_DEPS Ceres::ceres OpenImageIO::OpenImageIO glfw OpenGL::OpenGL OpenGL::EGL)
