# gesturecl_bench: every benchmark in one Google Benchmark binary (also `gesturecl bench`).
# Device work is timed with OpenCL profiling events (UseManualTime); peers (Eigen with OpenMP,
# oneDNN's RNN primitives) run on the same shapes in the same process.
find_package(OpenMP REQUIRED)
find_package(dnnl CONFIG QUIET)

add_executable(gesturecl_bench
    backend_bench.cpp
    bench_main.cpp
    bench_util.cpp
    dropout_bench.cpp
    gemm_bench.cpp
    generator_bench.cpp
    recurrent_bench.cpp
    stream_bench.cpp
    tensor_ops_bench.cpp
    minibatch_bench.cpp
    training_step_bench.cpp
    onednn_peer.cpp)
target_compile_features(gesturecl_bench PRIVATE cxx_std_17)
target_include_directories(gesturecl_bench PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_bench PRIVATE gesturecl::nn gesturecl::train gesturecl::eval gesturecl::tune benchmark::benchmark Eigen3::Eigen
                                              OpenMP::OpenMP_CXX gesturecl::warnings)
if(dnnl_FOUND)
  target_link_libraries(gesturecl_bench PRIVATE DNNL::dnnl)
  target_compile_definitions(gesturecl_bench PRIVATE GESTURECL_HAVE_ONEDNN)
else()
  message(STATUS "oneDNN not found: the recurrent benchmarks run without their peer")
endif()
target_compile_definitions(gesturecl_bench PRIVATE GESTURECL_VERSION="${PROJECT_VERSION}"
                           GESTURECL_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
                           GESTURECL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(gesturecl_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
# Eigen is a header library: without -march=native it compiles to SSE2 and would be a weak
# peer. The benchmark binary runs where it is built, so the peer gets the machine's vectors.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native GESTURECL_HAS_MARCH_NATIVE)
if(GESTURECL_HAS_MARCH_NATIVE)
  # (GCC 12 warns inside its own AVX-512 intrinsics headers when Eigen inlines them.)
  set_source_files_properties(gemm_bench.cpp PROPERTIES COMPILE_OPTIONS "-march=native;-Wno-maybe-uninitialized")
endif()
