# catra_library(NAME FOLDER SOURCES... DEPS ...)
#
# One library target per folder of the architecture page. The build enforces
# which folder may include which: the repository root is never on the include
# path. Instead each target publishes a private include root holding a single
# link, <root>/<FOLDER> -> the folder, so a file sees exactly the folders of the
# targets it links (its own and its DEPS), and an #include of any other folder
# fails to compile.
set(CATRA_WARNINGS -Wall -Wextra -Wpedantic -Werror)
# GCC 12 at -O3 reports -Wrestrict inside libstdc++'s own string concatenation
# ("literal" + std::string&&), a known false positive (GCC bug 105329, fixed in
# 13): a Release build would fail on correct code. Only that warning, only there.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND CATRA_WARNINGS -Wno-restrict)
endif()

# The include root of target NAME: <build>/include_roots/NAME/FOLDER -> FOLDER.
function(catra_include_root name folder out_var)
  set(root "${CMAKE_BINARY_DIR}/include_roots/${name}")
  get_filename_component(link_parent "${root}/${folder}" DIRECTORY)
  file(MAKE_DIRECTORY "${link_parent}")
  if(NOT EXISTS "${root}/${folder}")
    file(CREATE_LINK "${CMAKE_SOURCE_DIR}/${folder}" "${root}/${folder}" SYMBOLIC)
  endif()
  set(${out_var} "${root}" PARENT_SCOPE)
endfunction()

# A folder of headers only (engine/base/): an INTERFACE target with the same
# kind of include root.
function(catra_header_library name folder)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  catra_include_root(${name} ${folder} root)
  add_library(${name} INTERFACE)
  # Built: the include root; installed: include/catra, which holds FOLDER.
  target_include_directories(${name} INTERFACE "$<BUILD_INTERFACE:${root}>" "$<INSTALL_INTERFACE:include/catra>")
  target_link_libraries(${name} INTERFACE ${ARG_DEPS})
endfunction()

function(catra_library name folder)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  catra_include_root(${name} ${folder} root)
  add_library(${name} STATIC ${ARG_SOURCES})
  # Built: the include root; installed (cmake/install.cmake): include/catra,
  # which holds FOLDER's headers at the same relative paths.
  target_include_directories(${name} PUBLIC "$<BUILD_INTERFACE:${root}>" "$<INSTALL_INTERFACE:include/catra>")
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(${name} PRIVATE ${CATRA_WARNINGS})
  # libFuzzer's coverage where the harnesses' inputs lead (CMakeLists.txt, CATRA_FUZZ).
  if(CATRA_FUZZ)
    if(name IN_LIST CATRA_FUZZ_COVERAGE_TARGETS)
      target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link)
    endif()
    foreach(source IN LISTS ARG_SOURCES)
      get_filename_component(path "${source}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
      if(path IN_LIST CATRA_FUZZ_COVERAGE_SOURCES)
        set_property(SOURCE "${source}" APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
      endif()
    endforeach()
  endif()
endfunction()
