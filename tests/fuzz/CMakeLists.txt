# libFuzzer targets (clang only: configure with MAPLESS_FUZZ=ON; deploy/sanitize.sh does). The
# seed corpus of each target lives in corpus/<target>/; deploy/fuzz.sh runs them.
set(MAPLESS_FUZZ_TARGETS fuzz_ascii_map fuzz_ros_map fuzz_experiment fuzz_checkpoint fuzz_samples)
foreach(t ${MAPLESS_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${t} PRIVATE mapless_warnings)
endforeach()
target_link_libraries(fuzz_ascii_map PRIVATE mapless_simulator)
target_link_libraries(fuzz_ros_map PRIVATE mapless_simulator)
target_link_libraries(fuzz_experiment PRIVATE mapless_common)
target_link_libraries(fuzz_checkpoint PRIVATE mapless_trainer)
target_link_libraries(fuzz_samples PRIVATE mapless_dds)
