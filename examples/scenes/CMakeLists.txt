# The example scenes' maker (examples/scenes/README.md). Its outputs are
# committed beside it; `cmake --build build --target catra-make-scenes` and
# `build/examples/scenes/catra-make-scenes examples/scenes` remake them.
add_executable(catra-make-scenes make_scenes.cpp)
target_link_libraries(catra-make-scenes PRIVATE catra_render OpenImageIO::OpenImageIO)
target_compile_options(catra-make-scenes PRIVATE ${CATRA_WARNINGS})
