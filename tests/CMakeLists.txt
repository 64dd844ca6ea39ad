include(GoogleTest)

add_executable(rt_tests
  test_camera.cpp
  test_geometry.cpp
  test_shading.cpp
  test_render.cpp
  test_loader.cpp
  test_app.cpp
  test_bvh.cpp
  test_window.cpp
  test_output.cpp
  test_sampler.cpp
  test_adaptive.cpp
  test_lights.cpp
  test_glass.cpp
  test_mesh.cpp
  test_path.cpp
  test_fuzz_regressions.cpp
  test_faults.cpp
)
target_link_libraries(rt_tests PRIVATE rtapp GTest::gtest_main rt_stb ZLIB::ZLIB)
target_include_directories(rt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(rt_tests PRIVATE
  RT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RT_APP_PATH="$<TARGET_FILE:raytracer>"
  RT_WINDOW=$<BOOL:${SFML_FOUND}>)
add_dependencies(rt_tests raytracer)
gtest_discover_tests(rt_tests DISCOVERY_TIMEOUT 60)

# The benchmark pipeline end to end (quick sweep, resume, charts, scale, peer).
if(TARGET rtpeer)
  add_test(NAME BenchSmoke COMMAND bash ${PROJECT_SOURCE_DIR}/tests/bench_smoke.sh $<TARGET_FILE:raytracer> $<TARGET_FILE:rtpeer>)
else()
  add_test(NAME BenchSmoke COMMAND bash ${PROJECT_SOURCE_DIR}/tests/bench_smoke.sh $<TARGET_FILE:raytracer>)
endif()
# cmake --install: the program, scenes, desktop entry and icon, run from elsewhere.
add_test(NAME Install COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install_check.sh ${PROJECT_BINARY_DIR})

# Heavy: over 2 s; run in the Release suite only (scripts/test.sh --ci skips it elsewhere).
set_tests_properties(BenchSmoke PROPERTIES TIMEOUT 300 LABELS heavy)
