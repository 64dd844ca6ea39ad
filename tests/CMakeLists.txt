include(GoogleTest)

# The folders mirror Raytracer/core and Raytracer/app.
add_executable(rt_tests
  test_layers.cpp
  base/test_parallel.cpp
  math/test_aabb.cpp
  math/test_simd.cpp
  geometry/test_shapes.cpp
  geometry/test_mesh.cpp
  geometry/test_triangle.cpp
  bvh/test_bvh.cpp
  sampling/test_sampler.cpp
  scene/test_camera.cpp
  scene/test_scene.cpp
  scene/test_aggregate.cpp
  scene/test_texture.cpp
  scene/test_environment.cpp
  integrators/test_shading.cpp
  integrators/test_lights.cpp
  integrators/test_ggx.cpp
  integrators/test_glass.cpp
  integrators/test_integrator.cpp
  integrators/test_path.cpp
  render/test_render.cpp
  render/test_adaptive.cpp
  render/test_progressive.cpp
  render/test_budget.cpp
  io/test_loader.cpp
  io/test_mtl.cpp
  io/test_image_files.cpp
  io/test_fuzz_regressions.cpp
  app/test_app.cpp
  app/test_faults.cpp
  app/test_report.cpp
  app/test_setting_table.cpp
  app/test_window.cpp
  app/test_isa.cpp
  # The integrators' test hooks (integrators/testing.h), built into the tests only.
  ${PROJECT_SOURCE_DIR}/Raytracer/core/integrators/testing.cpp
)
target_link_libraries(rt_tests PRIVATE rtapp GTest::gtest_main rt_stb ZLIB::ZLIB)
target_include_directories(rt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(rt_tests PRIVATE
  RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RT_APP_PATH="$<TARGET_FILE:raytracer>"
  RT_ISA_LIST="${RT_ISA_LIST}"
  RT_WINDOW=$<BOOL:${SFML_FOUND}>)
# The app tests run the program: its link waits for it (a file dependency
# of the link step alone, so that the test files compile beside the core;
# add_dependencies held every test object back until the program was
# linked, leaving a core idle for a build's last app files).
set_property(TARGET rt_tests APPEND PROPERTY LINK_DEPENDS $<TARGET_FILE:raytracer>)
# The headers most test files start with, parsed once per test binary (a
# precompiled header) instead of once per file: the test binaries' build
# was a third parsing these.
set(rt_test_pch <gtest/gtest.h> <algorithm> <cmath> <filesystem> <fstream> <random> <string> <vector> <glm/glm.hpp>)
target_precompile_headers(rt_tests PRIVATE ${rt_test_pch})
# In batches of a few files, one translation unit each (RT_UNITY_TESTS): the
# code each file instantiates from the same headers is compiled once per
# batch, not once per file; under the sanitizers this was most of the suite's
# build. The files keep their helpers' names apart (a batch shares one
# anonymous namespace and every using-directive).
if(RT_UNITY_TESTS)
  set_target_properties(rt_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  # Compiled alone, so that its command stays in compile_commands.json for clang-tidy.
  set_source_files_properties(${PROJECT_SOURCE_DIR}/Raytracer/core/integrators/testing.cpp
                              TARGET_DIRECTORY rt_tests PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
gtest_discover_tests(rt_tests DISCOVERY_TIMEOUT 60)

# The benchmark pipeline end to end (quick sweep, resume, charts, scale, peer).
if(TARGET rtpeer)
  add_test(NAME BenchSmoke COMMAND bash ${PROJECT_SOURCE_DIR}/tests/bench_smoke.sh $<TARGET_FILE:raytracer> $<TARGET_FILE:rtpeer>)
else()
  add_test(NAME BenchSmoke COMMAND bash ${PROJECT_SOURCE_DIR}/tests/bench_smoke.sh $<TARGET_FILE:raytracer>)
endif()
# The longest tests first (ctest --parallel runs in descending COST where no
# timings of an earlier run exist, as in a fresh clone): the smoke test,
# started last, had run 78 s alone at the end of the suite.
set_tests_properties(BenchSmoke PROPERTIES COST 1000)
# bench/pfm.py's OpenEXR reader against the renderer's files (skipped without OpenEXR).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME BenchExrReader COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/bench/exr_check.py
           $<TARGET_FILE:raytracer> ${PROJECT_SOURCE_DIR})
  set_tests_properties(BenchExrReader PROPERTIES SKIP_RETURN_CODE 77)
endif()
# The kernels' own tests compiled into each wide copy (namespace and flags
# as the copy's, app/isa.h): packets of 8 against single rays, the width
# layer, the golden bits in-process. Skipped (exit 77) on a CPU without the
# copy's instructions; one ctest entry each, since listing the tests would
# run the copy's static constructors.
# A copy's tests are built only where this machine's CPU can run them (read
# from /proc/cpuinfo at configure time; built everywhere else): on a CPU
# without AVX-512 the avx512 binary would only ever be skipped, and it is
# 80 CPU-seconds of CI's build.
set(rt_cpu_flags "")
if(EXISTS /proc/cpuinfo)
  file(STRINGS /proc/cpuinfo rt_cpu_flags REGEX "^flags" LIMIT_COUNT 1)
endif()
set(rt_cpu_avx512 TRUE)
foreach(f avx512f avx512vl avx512bw avx512dq avx512cd)  # the copy's flags (Raytracer/CMakeLists.txt)
  if(rt_cpu_flags AND NOT rt_cpu_flags MATCHES " ${f}( |$)")
    set(rt_cpu_avx512 FALSE)
  endif()
endforeach()
if(RT_ISAS AND NOT MSVC)
  foreach(isa IN LISTS RT_ISAS)
    if(isa STREQUAL "avx512" AND NOT rt_cpu_avx512)
      message(STATUS "raytracer: this CPU has no AVX-512: rt_tests_avx512 (the avx512 copy's kernel tests) is not built")
      continue()
    endif()
    add_executable(rt_tests_${isa}
      math/test_simd.cpp
      geometry/test_triangle.cpp
      geometry/test_mesh.cpp
      bvh/test_bvh.cpp
      scene/test_camera.cpp
      scene/test_aggregate.cpp
      render/test_render.cpp
      ${PROJECT_SOURCE_DIR}/Raytracer/core/integrators/testing.cpp)
    target_compile_options(rt_tests_${isa} PRIVATE ${rt_${isa}_flags})
    target_precompile_headers(rt_tests_${isa} PRIVATE ${rt_test_pch})
    if(RT_UNITY_TESTS)
      set_target_properties(rt_tests_${isa} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
      set_source_files_properties(${PROJECT_SOURCE_DIR}/Raytracer/core/integrators/testing.cpp
                                  TARGET_DIRECTORY rt_tests_${isa} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
    endif()
    target_compile_definitions(rt_tests_${isa} PRIVATE rt=rt_${isa} RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # The entry is the baseline's: no flags, no renaming.
    add_library(rt_tests_main_${isa} OBJECT isa_tests_main.cpp)
    target_compile_definitions(rt_tests_main_${isa} PRIVATE RT_TEST_ISA="${isa}")
    target_include_directories(rt_tests_main_${isa} PRIVATE ${PROJECT_SOURCE_DIR}/Raytracer/app)
    target_link_libraries(rt_tests_main_${isa} PRIVATE GTest::gtest)
    target_link_libraries(rt_tests_${isa} PRIVATE rt_tests_main_${isa} rtapp_${isa} GTest::gtest rt_stb ZLIB::ZLIB)
    target_include_directories(rt_tests_${isa} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    add_test(NAME IsaTests.${isa} COMMAND rt_tests_${isa})
    set_tests_properties(IsaTests.${isa} PROPERTIES COST 500)
    set_tests_properties(IsaTests.${isa} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The copies for each instruction set: the baseline never runs a wide copy's code.
if(RT_ISAS AND UNIX AND NOT APPLE)
  find_package(Python3 COMPONENTS Interpreter)
  find_program(RT_NM nm)
  find_program(RT_OBJDUMP objdump)
  if(Python3_FOUND AND RT_NM AND RT_OBJDUMP)
    add_test(NAME IsaSymbols COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/isa_symbols.py
             $<TARGET_FILE:raytracer> ${PROJECT_BINARY_DIR}/Raytracer ${RT_ISAS})
  endif()
endif()
# cmake --install: the program, scenes, desktop entry and icon, run from elsewhere.
add_test(NAME Install COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install_check.sh ${PROJECT_BINARY_DIR})

# Heavy: over 2 s; run in the Release suite only (scripts/test.sh --ci skips it elsewhere).
set_tests_properties(BenchSmoke PROPERTIES TIMEOUT 300 LABELS heavy)
