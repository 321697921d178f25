# The presenters call GL entry points directly (GL_GLEXT_PROTOTYPES) and get
# them from libglvnd's libOpenGL (OpenGL::OpenGL), which dispatches to the
# current context whether EGL (OpenGL::EGL, the offscreen presenter) or GLX
# (made by GLFW, the window presenter) made it.
catra_library(catra_display_presenters display/presenters
  SOURCES presenter_checks.cpp
          gl_renderer.cpp
          egl_context.cpp
          offscreen_presenter.cpp
          offscreen_display.cpp
          glfw_library.cpp
          glfw_keys.cpp
          window_presenter.cpp
          window_tiling.cpp
          window_display.cpp
          key_map.cpp
          human_observer.cpp
          through_display_observer.cpp
  DEPS catra_display_layout catra_engine_core catra_engine_optics
  PRIVATE_DEPS glfw OpenGL::OpenGL OpenGL::EGL)
