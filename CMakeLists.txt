cmake_minimum_required(VERSION 3.25)
project(Raytracer VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # build*/compile_commands.json, for clangd and clang-tidy
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RT_STATS "Count rays, box tests and object tests (costs < 3 % of render time)" ON)
option(RT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RT_UNITY_TESTS "Compile the test files in batches (CMake's unity build): a third less CPU time for the tests' fresh build" ON)
option(RT_FUZZ "Build the libFuzzer targets tests/fuzz (Clang only; see scripts/fuzz.sh)" OFF)
option(RT_NATIVE "Compile for this machine's CPU (-march=native); off keeps the binary portable" OFF)
option(RT_ISA_VARIANTS "Also compile the program for AVX2 and AVX-512, chosen at start from the CPU (x86-64, GCC or Clang)" ON)

# Images are bit-identical across instruction sets: no fused multiply-add
# unless the code writes one (contraction would round differently wherever
# the CPU has FMA, as -march=native builds do). MSVC's default /fp:precise
# does not contract either.
if(MSVC)
  add_compile_options(/W4 /permissive- /utf-8 /fp:precise)
else()
  add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)
  # GCC 12's -Wrestrict misfires inside std::string's operator+ at -O2 and above
  # (GCC bug 105651, fixed in 13): it warns on every "literal" + std::string.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-restrict)
  endif()
  if(RT_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()

find_package(glm REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # the PNG writer's deflate
find_package(tinyobjloader REQUIRED)  # OBJ meshes; no version argument: Debian's says "2rc10", which no version request matches
find_package(SFML 2.5 COMPONENTS graphics window system)
# OpenEXR images (--output x.exr, --merge): Debian's libopenexr-dev, which
# scripts/setup.sh installs; without it the program refuses .exr and says why.
find_package(OpenEXR 3 CONFIG QUIET)
if(NOT OpenEXR_FOUND)
  message(STATUS "raytracer: no OpenEXR found (libopenexr-dev): .exr images are refused")
endif()

# stb_image (the tests read PNGs with it): Debian ships a compiled libstb
# (pkg-config "stb"); elsewhere (vcpkg, Homebrew) stb is headers only and the
# test that uses it compiles the implementation.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(STB IMPORTED_TARGET stb)
endif()
# rt_stb: what a target links for stb. RT_STB_HEADERS_ONLY asks the one
# source file that uses each header to compile its implementation
# (Raytracer/core/io/texture_file.cpp, for stb_image).
add_library(rt_stb INTERFACE)
if(STB_FOUND)
  target_link_libraries(rt_stb INTERFACE PkgConfig::STB)
else()
  find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
  target_include_directories(rt_stb INTERFACE ${STB_INCLUDE_DIR})
  target_compile_definitions(rt_stb INTERFACE RT_STB_HEADERS_ONLY=1)
endif()

add_subdirectory(Raytracer)
add_subdirectory(bench)

if(RT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RT_FUZZ needs Clang (libFuzzer): configure with CXX=clang++")
  endif()
  add_subdirectory(tests/fuzz)
endif()

if(RT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

# `cmake --install build`: the program and its scenes, which it finds in
# <prefix>/share/raytracer/scenes whatever the working directory.
install(TARGETS raytracer RUNTIME DESTINATION bin)
install(DIRECTORY scenes/ DESTINATION share/raytracer/scenes)  # every file a scene may name, not only *.toml
# A desktop entry (Open with raytracer on a scene file; the default scene
# when started from a menu) and its icon.
if(UNIX AND NOT APPLE)
  install(FILES Raytracer/app/raytracer.desktop DESTINATION share/applications)
  install(FILES Raytracer/app/raytracer.png DESTINATION share/icons/hicolor/256x256/apps)
  # The scenes' MIME type; the desktop's caches are refreshed when installing
  # straight into a prefix (a package's DESTDIR staging leaves that to its
  # installer).
  install(FILES Raytracer/app/raytracer-scene.xml DESTINATION share/mime/packages)
  install(CODE [[
    if(NOT "$ENV{DESTDIR}")
      find_program(RT_UPDATE_MIME update-mime-database)
      find_program(RT_UPDATE_DESKTOP update-desktop-database)
      if(RT_UPDATE_MIME)
        execute_process(COMMAND "${RT_UPDATE_MIME}" "${CMAKE_INSTALL_PREFIX}/share/mime" OUTPUT_QUIET ERROR_QUIET)
      endif()
      if(RT_UPDATE_DESKTOP)
        execute_process(COMMAND "${RT_UPDATE_DESKTOP}" "${CMAKE_INSTALL_PREFIX}/share/applications" OUTPUT_QUIET ERROR_QUIET)
      endif()
    endif()
  ]])
endif()
