# The core library: geometry, scene, loader, renderer, image output. No SFML here.
add_library(rtcore STATIC
  core/atomic_file.cpp
  core/bvh.cpp
  core/bvh_build.cpp
  core/camera.cpp
  core/error.cpp
  core/image.cpp
  core/input_file.cpp
  core/memory.cpp
  core/mesh.cpp
  core/obj.cpp
  core/path.cpp
  core/direct_light.cpp
  core/plane.cpp
  core/rect.cpp
  core/adaptive.cpp
  core/render.cpp
  core/scene.cpp
  core/scene_loader.cpp
  core/sphere.cpp
  core/sphere_set.cpp
  core/toml_depth.cpp
)
target_include_directories(rtcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_link_libraries(rtcore PUBLIC glm::glm Threads::Threads PRIVATE tomlplusplus::tomlplusplus ZLIB::ZLIB tinyobjloader::tinyobjloader)
if(WIN32)
  target_link_libraries(rtcore PRIVATE psapi)  # GetProcessMemoryInfo (memory.cpp)
endif()
if(RT_STATS)
  target_compile_definitions(rtcore PUBLIC RT_STATS=1)
else()
  target_compile_definitions(rtcore PUBLIC RT_STATS=0)
endif()

# The application: command line, headless output (and the preview window later).
add_library(rtapp STATIC app/options.cpp app/scene_text.cpp app/signals.cpp app/slices.cpp)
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
