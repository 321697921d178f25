# The renderer (the paper's section 4): how the measured eye sees a scene.
# Beside observers/: it reads eye files and map sets, and nothing in the
# session loop uses it. FFTW has no CMake package (pkg-config; its threads
# library is not used: the renderer spreads whole transforms over its own
# threads, so that a view does not depend on the thread count).
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
catra_library(catra_render render
  SOURCES aperture.cpp kernel.cpp depth_psf.cpp glare.cpp fft_grid.cpp view_renderer.cpp scene_io.cpp image_compare.cpp
  DEPS catra_observers catra_engine_core
  PRIVATE_DEPS PkgConfig::FFTW3F OpenImageIO::OpenImageIO Threads::Threads)
