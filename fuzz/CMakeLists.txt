# libFuzzer targets, one per reader (docs/hostile-input.md; scripts/fuzz.sh builds and runs them).
# Built only with -DGESTURECL_BUILD_FUZZ=ON and clang; the top level then compiles everything
# with -fsanitize=fuzzer-no-link for coverage, and these link libFuzzer's main.
foreach(target audio motion phases safetensors config dataset)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_features(fuzz_${target} PRIVATE cxx_std_17)
  target_include_directories(fuzz_${target} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${target} PRIVATE gesturecl::train gesturecl::warnings)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
endforeach()
