# libFuzzer targets: the scene loader with its OBJ files (fuzz_scene) and
# --merge's readers (fuzz_merge). Configured with Clang and
# -fsanitize=fuzzer-no-link,... in CMAKE_CXX_FLAGS (scripts/fuzz.sh does it).
add_executable(fuzz_scene fuzz_scene.cpp)
target_link_libraries(fuzz_scene PRIVATE rtapp)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
add_executable(fuzz_merge fuzz_merge.cpp)
target_link_libraries(fuzz_merge PRIVATE rtapp)
target_link_options(fuzz_merge PRIVATE -fsanitize=fuzzer)
