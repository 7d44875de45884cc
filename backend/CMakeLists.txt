set(embedded_cpp "${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp")
gesturecl_embed_kernels(OUTPUT "${embedded_cpp}" FILES ${GESTURECL_KERNEL_FILES})

add_library(gesturecl_backend STATIC
    context.cpp
    device.cpp
    error.cpp
    fault.cpp
    kernel.cpp
    kernel_source.cpp
    profiling.cpp
    program_cache.cpp
    tuning.cpp
    verbosity.cpp
    "${embedded_cpp}")
add_library(gesturecl::backend ALIAS gesturecl_backend)
target_compile_features(gesturecl_backend PUBLIC cxx_std_17)
target_include_directories(gesturecl_backend PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_definitions(gesturecl_backend PUBLIC
    CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
    CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(gesturecl_backend
    PUBLIC OpenCL::OpenCL OpenCL::HeadersCpp
    PRIVATE gesturecl::warnings)
