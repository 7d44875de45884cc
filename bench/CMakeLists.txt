# Google Benchmark binaries. Device work is timed with OpenCL profiling events (UseManualTime).
add_executable(backend_bench backend_bench.cpp)
target_compile_features(backend_bench PRIVATE cxx_std_17)
target_link_libraries(backend_bench PRIVATE gesturecl::backend benchmark::benchmark
                                            gesturecl::warnings)
