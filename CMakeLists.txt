cmake_minimum_required(VERSION 3.25)
project(solidray VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SOLIDRAY_SANITIZE "Build with -fsanitize=address,undefined (clang: see tools/dev sanitize)" OFF)
option(SOLIDRAY_FUZZ "Also build the libFuzzer targets with libFuzzer (needs SOLIDRAY_SANITIZE and clang)" OFF)
option(SOLIDRAY_TSAN "Build with -fsanitize=thread (see tools/dev tsan)" OFF)
add_compile_options(-Wall -Wextra)
if(SOLIDRAY_FUZZ AND NOT SOLIDRAY_SANITIZE)
  message(FATAL_ERROR "SOLIDRAY_FUZZ needs SOLIDRAY_SANITIZE=ON")
endif()
if(SOLIDRAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SOLIDRAY_FUZZ)
  # Coverage for libFuzzer in every library; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SOLIDRAY_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# CTest first: CGAL's config switches BUILD_TESTING off.
include(CTest)
find_package(glm REQUIRED)
find_package(CGAL REQUIRED)
find_package(Threads REQUIRED)
# Debian's OpenImageIO CMake target names a missing opencv4 folder; pkg-config works.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
# FreeType reads the TrueType outlines of text { } (geometry/font.cpp only).
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)

# Each folder is one static library; the sources are found by glob so that adding a file
# needs no edit here (CONFIGURE_DEPENDS re-globs at build time).
# func: compiled user functions and POV-Ray's internal functions, below geometry (isosurfaces).
file(GLOB FUNC_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/func/*.cpp)
add_library(solidray_func STATIC ${FUNC_SOURCES})
target_include_directories(solidray_func PUBLIC ${CMAKE_SOURCE_DIR})

file(GLOB GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/geometry/*.cpp)
add_library(solidray_geometry STATIC ${GEOMETRY_SOURCES})
target_include_directories(solidray_geometry PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(solidray_geometry PUBLIC solidray_func glm::glm PRIVATE CGAL::CGAL PkgConfig::FREETYPE)

# Image files: scene images decoded as POV-Ray does, PNG through libpng, the rest through the
# OpenImageIO module; below lang (which reads scene images at parse time) and render (which
# writes pictures).
file(GLOB IMAGEFILE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/imagefile/*.cpp)
list(REMOVE_ITEM IMAGEFILE_SOURCES ${CMAKE_SOURCE_DIR}/imagefile/oiio_module.cpp)
add_library(solidray_imagefile STATIC ${IMAGEFILE_SOURCES})
target_include_directories(solidray_imagefile PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(solidray_imagefile PUBLIC ${CMAKE_DL_LIBS} PRIVATE PkgConfig::PNG)

file(GLOB LANG_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lang/*.cpp)
add_library(solidray_lang STATIC ${LANG_SOURCES})
target_link_libraries(solidray_lang PUBLIC solidray_geometry solidray_imagefile)

file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/render/*.cpp)
list(REMOVE_ITEM RENDER_SOURCES ${CMAKE_SOURCE_DIR}/render/main.cpp)
add_library(solidray_render STATIC ${RENDER_SOURCES})
target_link_libraries(solidray_render PUBLIC solidray_lang Threads::Threads)
target_compile_definitions(solidray_render PRIVATE SOLIDRAY_VERSION="${PROJECT_VERSION}")

# OpenImageIO pulls in ~260 shared libraries (~0.4 s at start-up), so it lives in a module that
# is loaded only for formats other than PNG (imagefile/oiio_loader.cpp).
add_library(solidray_oiio MODULE imagefile/oiio_module.cpp)
target_link_libraries(solidray_oiio PRIVATE PkgConfig::OIIO)
set_target_properties(solidray_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(solidray render/main.cpp)
target_link_libraries(solidray PRIVATE solidray_render)
add_dependencies(solidray solidray_oiio)
# The binary lands at build/solidray, as the README promises.
set_target_properties(solidray PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# cmake --install build --prefix P: P/bin/solidray, P/lib/solidray/libsolidray_oiio.so, the docs.
install(TARGETS solidray RUNTIME DESTINATION bin)
install(TARGETS solidray_oiio LIBRARY DESTINATION lib/solidray)
install(FILES README.md DESTINATION share/doc/solidray)
install(DIRECTORY docs/ DESTINATION share/doc/solidray)

add_subdirectory(fuzz)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
