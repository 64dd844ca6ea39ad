# The core library, in layers (ARCHITECTURE.md): each folder includes only
# the folders listed before it. No SFML here.
set(RT_CORE_SOURCES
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
  core/render/budget.cpp
  core/render/image.cpp
  core/render/progressive.cpp
  core/render/render.cpp
  core/io/atomic_file.cpp
  core/io/image_file.cpp
  core/io/exr.cpp
  core/io/texture_file.cpp
  core/io/input_file.cpp
  core/io/obj.cpp
  core/io/mtl.cpp
  core/io/scene_loader.cpp
  core/io/setting_table.cpp
  core/io/toml_depth.cpp
)
# The application: command line, headless output (and the preview window later).
set(RT_APP_SOURCES app/options.cpp app/report.cpp app/scene_text.cpp app/signals.cpp app/slices.cpp)
# The command line is parsed once, and CLI11's templates made options.cpp
# the longest compile of the program in every build (on the AMD EPYC: 14.5 s
# at -O3, 52 s under the sanitizers at -O2; 8.8 s and 44 s at -O1, in each
# of the program's copies). A later -O wins with GCC and Clang.
if(NOT MSVC)
  set_source_files_properties(app/options.cpp PROPERTIES COMPILE_OPTIONS -O1)
endif()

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

# One variant of the core, the application and the program's main part: the
# libraries NAME (rtcore, rtapp, rtmain for the baseline build; rtcore_avx2
# and so on for the others), compiled with FLAGS. DEFINES renames the
# namespace (rt=rt_avx2) so each variant's code, inline functions and
# templates included, has symbols of its own: no variant's copy of an inline
# function can stand in for another's (tests/isa_symbols.py checks what is
# left: std and glm inlines, whose baseline copies come first on the link line).
function(rt_variant suffix flags defines)
  add_library(rtcore${suffix} STATIC ${RT_CORE_SOURCES})
  target_include_directories(rtcore${suffix} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
  target_link_libraries(rtcore${suffix} PUBLIC glm::glm Threads::Threads PRIVATE tomlplusplus::tomlplusplus ZLIB::ZLIB tinyobjloader::tinyobjloader rt_stb)
  if(OpenEXR_FOUND)
    target_link_libraries(rtcore${suffix} PRIVATE OpenEXR::OpenEXR)
    target_compile_definitions(rtcore${suffix} PUBLIC RT_HAVE_OPENEXR=1)
  else()
    target_compile_definitions(rtcore${suffix} PUBLIC RT_HAVE_OPENEXR=0)
  endif()
  if(WIN32)
    target_link_libraries(rtcore${suffix} PRIVATE psapi)  # GetProcessMemoryInfo (base/memory.cpp)
  endif()
  if(RT_STATS)
    target_compile_definitions(rtcore${suffix} PUBLIC RT_STATS=1)
  else()
    target_compile_definitions(rtcore${suffix} PUBLIC RT_STATS=0)
  endif()

  # The application: command line, reports, headless output.
  add_library(rtapp${suffix} STATIC ${RT_APP_SOURCES})
  target_include_directories(rtapp${suffix} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
  target_link_libraries(rtapp${suffix} PUBLIC rtcore${suffix} PRIVATE CLI11::CLI11)
  target_compile_definitions(rtapp${suffix} PRIVATE RT_SOURCE_SCENES="${PROJECT_SOURCE_DIR}/scenes"
                             RT_VERSION="${PROJECT_VERSION}" RT_COMMIT="${RT_COMMIT}"
                             RT_BUILD_TYPE="${CMAKE_BUILD_TYPE}" RT_BUILD_FLAGS="${rt_flags}"
                             RT_ISA_LIST="${rt_isa_list}")

  # The program's body (rt::app::program) with its preview window, when SFML is there.
  add_library(rtmain${suffix} STATIC app/main.cpp)
  target_link_libraries(rtmain${suffix} PUBLIC rtapp${suffix})
  if(SFML_FOUND)
    target_sources(rtmain${suffix} PRIVATE app/window.cpp app/error_window.cpp app/display.cpp)
    target_link_libraries(rtmain${suffix} PUBLIC sfml-graphics sfml-window sfml-system)
    if(UNIX AND NOT APPLE)
      target_link_libraries(rtmain${suffix} PUBLIC X11::X11 ${CMAKE_DL_LIBS})
    endif()
    target_compile_definitions(rtmain${suffix} PRIVATE RT_WINDOW=1)
  else()
    target_compile_definitions(rtmain${suffix} PRIVATE RT_WINDOW=0)
  endif()
  foreach(lib rtcore${suffix} rtapp${suffix} rtmain${suffix})
    target_compile_options(${lib} PRIVATE ${flags})
    target_compile_definitions(${lib} PRIVATE ${defines})
  endforeach()  # PRIVATE: what links a variant (the dispatcher) is compiled for the baseline, names unchanged
endfunction()

if(SFML_FOUND AND UNIX AND NOT APPLE)
  find_package(X11 REQUIRED)
endif()
if(NOT SFML_FOUND)
  message(STATUS "raytracer: SFML 2.5 not found: raytracer is built without its preview window")
endif()

# The wider variants, chosen at start by app/isa_main.cpp from what the CPU
# reports (--isa, RT_ISA). Each is the same source compiled for its
# instruction set; -ffp-contract=off (above) keeps their images the
# baseline's bit for bit. Not with RT_NATIVE (one machine's build) or MSVC
# (its /arch flags would need a cpuid check of their own: not yet written).
set(RT_ISAS "")
set(rt_avx2_flags -mavx2 -mfma -mbmi -mbmi2 -mpopcnt)
set(rt_avx512_flags ${rt_avx2_flags} -mavx512f -mavx512vl -mavx512bw -mavx512dq -mavx512cd)
if(RT_ISA_VARIANTS AND NOT RT_NATIVE AND NOT MSVC AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  list(APPEND RT_ISAS avx2)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-mavx512f -mavx512vl -mavx512bw -mavx512dq -mavx512cd" RT_HAS_AVX512_FLAGS)
  if(RT_HAS_AVX512_FLAGS)
    list(APPEND RT_ISAS avx512)
  endif()
endif()
if(RT_NATIVE)
  set(rt_isa_list "one copy, for this machine (RT_NATIVE)")
else()
  set(rt_isa_list "sse2")
  foreach(isa IN LISTS RT_ISAS)
    string(APPEND rt_isa_list ", ${isa}")
  endforeach()
endif()
set(RT_ISAS "${RT_ISAS}" PARENT_SCOPE)
set(rt_avx2_flags "${rt_avx2_flags}" PARENT_SCOPE)  # for the tests compiled into each copy
set(rt_avx512_flags "${rt_avx512_flags}" PARENT_SCOPE)
set(RT_ISA_LIST "${rt_isa_list}" PARENT_SCOPE)  # for the tests

# The baseline variant: what the tests, benchmarks and fuzzers link.
rt_variant("" "" "")
foreach(isa IN LISTS RT_ISAS)
  rt_variant(_${isa} "${rt_${isa}_flags}" "rt=rt_${isa}")
endforeach()

add_executable(raytracer app/isa_main.cpp)
# The baseline first: where a variant's object and the baseline's define the
# same inline function of std or glm, the linker keeps the first, which any
# CPU can run.
# Every baseline library is named before any variant's, so the linker has
# loaded all of them before it reads a variant.
target_link_libraries(raytracer PRIVATE rtmain rtapp rtcore)
foreach(isa IN LISTS RT_ISAS)
  target_link_libraries(raytracer PRIVATE rtmain_${isa} rtapp_${isa} rtcore_${isa})
  string(TOUPPER ${isa} isa_upper)
  target_compile_definitions(raytracer PRIVATE RT_HAS_${isa_upper}=1)
endforeach()
target_compile_definitions(raytracer PRIVATE RT_WINDOW=$<BOOL:${SFML_FOUND}>)
# The tests and scripts find the executable at the top of the build tree.
set_target_properties(raytracer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
