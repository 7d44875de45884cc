cmake_minimum_required(VERSION 3.20)
project(gesturecl VERSION 0.1.0 DESCRIPTION "Speech-driven gesture generation in OpenCL"
        LANGUAGES CXX)

option(GESTURECL_BUILD_TESTS "Build the GoogleTest suites and register them with ctest" ON)
option(GESTURECL_BUILD_BENCH "Build the Google Benchmark binaries" ON)
# A sanitizer build: -DGESTURECL_SANITIZE=address,undefined builds every target (ours, the
# tests, the benchmarks) with -fsanitize=address,undefined, and any UBSan report aborts the
# program (-fno-sanitize-recover), so a report fails its test. OpenCL kernels are compiled by
# the driver and are not instrumented (oclgrind checks them).
set(GESTURECL_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (empty: none)")
# libFuzzer targets for every reader (fuzz/): needs clang (-DCMAKE_CXX_COMPILER=clang++).
option(GESTURECL_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(GESTURECL_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GESTURECL_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(GESTURECL_SANITIZE)
  add_compile_options(-fsanitize=${GESTURECL_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${GESTURECL_SANITIZE})
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(EmbedKernels)

find_package(OpenCL REQUIRED)
find_package(OpenCLHeaders REQUIRED)
find_package(OpenCLHeadersCpp REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
# Data-parallel training (mpirun -np N gesturecl train, train/distributed.hpp): optional. Without
# MPI the build trains in one process as before, and refuses to run under an MPI launcher.
option(GESTURECL_WITH_MPI "Use MPI for data-parallel training when CMake's FindMPI finds it" ON)
if(GESTURECL_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(MPI_CXX_FOUND)
  message(STATUS "gesturecl: MPI ${MPI_CXX_VERSION} found: data-parallel training (mpirun -np N gesturecl train)")
else()
  message(STATUS "gesturecl: no MPI: training runs in one process")
endif()

# Warnings for our own targets only (third-party headers are system headers).
add_library(gesturecl_warnings INTERFACE)
target_compile_options(gesturecl_warnings INTERFACE -Wall -Wextra)
add_library(gesturecl::warnings ALIAS gesturecl_warnings)

add_subdirectory(kernels)
add_subdirectory(backend)
add_subdirectory(io)
add_subdirectory(config)
add_subdirectory(nn)
add_subdirectory(conformance)
add_subdirectory(tune)
add_subdirectory(data)
add_subdirectory(train)
add_subdirectory(eval)
add_subdirectory(app)

if(GESTURECL_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GESTURECL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(GESTURECL_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# cmake --install BUILD --prefix PREFIX: the command in PREFIX/bin, the configs (with the joint
# maps) and the helper scripts in PREFIX/share/gesturecl, where an installed gesturecl finds
# them from its own path (io/resources.hpp), the docs in PREFIX/share/doc/gesturecl, and the
# benchmark binary in PREFIX/libexec/gesturecl for `gesturecl bench`. The viewer page and the
# kernels are compiled into the binary.
include(GNUInstallDirs)
install(TARGETS gesturecl RUNTIME DESTINATION bin)
install(DIRECTORY configs/ DESTINATION share/gesturecl/configs)
install(PROGRAMS scripts/plots.py scripts/render.py scripts/gesturecl_torch.py scripts/bench_compare.py
        DESTINATION share/gesturecl/scripts)
install(FILES scripts/safetensors_io.py DESTINATION share/gesturecl/scripts)
install(FILES README.md DESTINATION share/doc/gesturecl)
install(DIRECTORY docs/ DESTINATION share/doc/gesturecl/docs)
if(GESTURECL_BUILD_BENCH)
  install(TARGETS gesturecl_bench RUNTIME DESTINATION libexec/gesturecl)
endif()
