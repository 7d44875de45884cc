# Google Benchmark binaries. Device work is timed with OpenCL profiling events (UseManualTime).
function(gesturecl_add_bench name)
  add_executable(${name} ${name}.cpp)
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_link_libraries(${name} PRIVATE gesturecl::nn benchmark::benchmark gesturecl::warnings)
endfunction()

gesturecl_add_bench(backend_bench)
gesturecl_add_bench(gemm_bench)
