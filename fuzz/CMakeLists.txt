# libFuzzer targets (clang only; tools/fuzz.sh builds and runs them, .ci/run through it).
foreach(target scene particles dump)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_scene PRIVATE dem_scene)
target_link_libraries(fuzz_particles PRIVATE dem_scene)
target_link_libraries(fuzz_dump PRIVATE dem_dumpfile)
