# libFuzzer target for the scene loader: configured with Clang and
# -fsanitize=fuzzer-no-link,... in CMAKE_CXX_FLAGS (scripts/fuzz.sh does it).
add_executable(fuzz_scene fuzz_scene.cpp)
target_link_libraries(fuzz_scene PRIVATE rtcore)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
