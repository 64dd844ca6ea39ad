# The core library, in layers (ARCHITECTURE.md): each folder includes only
# the folders listed before it. No SFML here.
add_library(rtcore STATIC
  core/base/error.cpp
  core/base/memory.cpp
  core/bvh/build.cpp
  core/bvh/bvh.cpp
  core/geometry/mesh.cpp
  core/geometry/plane.cpp
  core/geometry/rect.cpp
  core/geometry/sphere.cpp
  core/geometry/sphere_set.cpp
  core/scene/aggregate.cpp
  core/scene/camera.cpp
  core/scene/memory_estimate.cpp
  core/scene/scene.cpp
  core/integrators/direct_light.cpp
  core/integrators/integrator.cpp
  core/integrators/path.cpp
  core/integrators/whitted.cpp
  core/render/adaptive.cpp
  core/render/image.cpp
  core/render/progressive.cpp
  core/render/render.cpp
  core/io/atomic_file.cpp
  core/io/image_file.cpp
  core/io/input_file.cpp
  core/io/obj.cpp
  core/io/scene_loader.cpp
  core/io/setting_table.cpp
  core/io/toml_depth.cpp
)
target_include_directories(rtcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_link_libraries(rtcore PUBLIC glm::glm Threads::Threads PRIVATE tomlplusplus::tomlplusplus ZLIB::ZLIB tinyobjloader::tinyobjloader)
if(WIN32)
  target_link_libraries(rtcore PRIVATE psapi)  # GetProcessMemoryInfo (base/memory.cpp)
endif()
if(RT_STATS)
  target_compile_definitions(rtcore PUBLIC RT_STATS=1)
else()
  target_compile_definitions(rtcore PUBLIC RT_STATS=0)
endif()

# The application: command line, headless output (and the preview window later).
add_library(rtapp STATIC app/options.cpp app/report.cpp app/scene_text.cpp app/signals.cpp app/slices.cpp)
target_include_directories(rtapp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(rtapp PUBLIC rtcore PRIVATE CLI11::CLI11)
target_compile_definitions(rtapp PRIVATE RT_SOURCE_SCENES="${PROJECT_SOURCE_DIR}/scenes")
# For --version: the commit at configure time, the build type and its flags.
find_package(Git QUIET)
set(RT_COMMIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} describe --always --dirty
                  OUTPUT_VARIABLE RT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT RT_COMMIT)
    set(RT_COMMIT "unknown")
  endif()
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" rt_build_upper)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${rt_build_upper}}" rt_flags)
if(RT_NATIVE)
  string(APPEND rt_flags " -march=native")
endif()
target_compile_definitions(rtapp PRIVATE RT_VERSION="${PROJECT_VERSION}" RT_COMMIT="${RT_COMMIT}"
                           RT_BUILD_TYPE="${CMAKE_BUILD_TYPE}" RT_BUILD_FLAGS="${rt_flags}")

add_executable(raytracer app/main.cpp)
target_link_libraries(raytracer PRIVATE rtapp)
# The preview window, when SFML is there; without it the program renders to files.
if(SFML_FOUND)
  target_sources(raytracer PRIVATE app/window.cpp app/error_window.cpp app/display.cpp)
  target_link_libraries(raytracer PRIVATE sfml-graphics sfml-window sfml-system)
  if(UNIX AND NOT APPLE)
    find_package(X11 REQUIRED)
    target_link_libraries(raytracer PRIVATE X11::X11 ${CMAKE_DL_LIBS})
  endif()
  target_compile_definitions(raytracer PRIVATE RT_WINDOW=1)
else()
  message(STATUS "raytracer: SFML 2.5 not found: raytracer is built without its preview window")
  target_compile_definitions(raytracer PRIVATE RT_WINDOW=0)
endif()
# The tests and scripts find the executable at the top of the build tree.
set_target_properties(raytracer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
