# Optional libFuzzer targets (docs/robustness.md), built with -DGRASPMAP_LIBFUZZER=ON and clang.
# The top-level CMakeLists.txt instruments the whole build (-fsanitize=fuzzer-no-link and the
# sanitizers of GRASPMAP_LIBFUZZER_SANITIZERS); here only the entry points link -fsanitize=fuzzer.
set(GRASPMAP_LIBFUZZER_TARGETS ply off obj stl pcd ply_cloud map hand_yaml generate_config batch_manifest replay_script contacts_csv)
add_custom_target(libfuzzer_targets)
foreach(t IN LISTS GRASPMAP_LIBFUZZER_TARGETS)
  add_executable(fuzz_${t} target.cpp)
  target_link_libraries(fuzz_${t} PRIVATE graspmap::all)
  target_compile_definitions(fuzz_${t} PRIVATE GRASPMAP_FUZZ_TARGET="${t}")
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(libfuzzer_targets fuzz_${t})
endforeach()

# The seed corpora: fuzz_seeds DIR writes DIR/<target>/seed<n>.
add_executable(fuzz_seeds seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE graspmap::all)
target_compile_definitions(fuzz_seeds PRIVATE GRASPMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(libfuzzer_targets fuzz_seeds)
