add_library(gesturecl_train STATIC
    batches.cpp
    metrics.cpp
    steps.cpp
    distributed.cpp
    run_dir.cpp
    schedule.cpp
    classifier.cpp
    pretrain.cpp
    phase_pretrain.cpp
    motion_pretrain.cpp
    adversarial.cpp
    provenance.cpp)
add_library(gesturecl::train ALIAS gesturecl_train)
# build_info.hpp (the version and git commit, for the provenance that models record), rewritten
# at every build only when the commit changes.
add_custom_target(gesturecl_build_info
    COMMAND "${CMAKE_COMMAND}" "-DSOURCE=${PROJECT_SOURCE_DIR}" "-DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.hpp"
            "-DVERSION=${PROJECT_VERSION}" -P "${PROJECT_SOURCE_DIR}/cmake/BuildInfoScript.cmake"
    BYPRODUCTS "${CMAKE_CURRENT_BINARY_DIR}/build_info.hpp"
    COMMENT "Recording the build's commit"
    VERBATIM)
add_dependencies(gesturecl_train gesturecl_build_info)
target_include_directories(gesturecl_train PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
target_compile_features(gesturecl_train PUBLIC cxx_std_17)
target_link_libraries(gesturecl_train PUBLIC gesturecl::nn gesturecl::data PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Eigen3::Eigen gesturecl::warnings)
if(MPI_CXX_FOUND)
  target_link_libraries(gesturecl_train PRIVATE MPI::MPI_CXX)
  # The C API only: OpenMPI's and MPICH's deprecated C++ bindings stay out.
  target_compile_definitions(gesturecl_train PRIVATE GESTURECL_HAVE_MPI OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
