include(GoogleTest)

# What every test binary shares: the test device, the tolerance helper.
add_library(gesturecl_test_support STATIC test_context.cpp tolerance.cpp)
target_compile_features(gesturecl_test_support PUBLIC cxx_std_17)
target_include_directories(gesturecl_test_support PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_test_support PUBLIC gesturecl::nn GTest::gtest
                      PRIVATE gesturecl::warnings)

# gesturecl_add_test(<name> SOURCES <files...> [LABELS <labels...>])
# One GoogleTest binary; every TEST becomes its own ctest test carrying the labels.
function(gesturecl_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE gesturecl_test_support GTest::gtest_main
                                        gesturecl::warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

gesturecl_add_test(backend_test
    SOURCES backend_device_test.cpp backend_buffer_test.cpp backend_kernel_test.cpp
    LABELS backend)

gesturecl_add_test(lstm_test SOURCES lstm_test.cpp LABELS kernels)
gesturecl_add_test(bilstm_test SOURCES bilstm_test.cpp LABELS kernels)
gesturecl_add_test(gru_test SOURCES gru_test.cpp LABELS kernels)
gesturecl_add_test(gemm_test SOURCES gemm_test.cpp LABELS kernels)
gesturecl_add_test(minibatch_test SOURCES minibatch_test.cpp LABELS kernels)
gesturecl_add_test(dropout_test SOURCES dropout_test.cpp LABELS kernels)

# The same backend tests on the oclgrind simulator, which fails the run on any invalid access,
# data race or uninitialised read that it logs (oclgrind itself exits 0 on those).
find_program(OCLGRIND_EXECUTABLE oclgrind)
if(OCLGRIND_EXECUTABLE)
  add_test(NAME backend_oclgrind
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/oclgrind/run_oclgrind.sh" $<TARGET_FILE:backend_test>)
  set_tests_properties(backend_oclgrind PROPERTIES LABELS "backend;oclgrind" TIMEOUT 600)
else()
  message(STATUS "oclgrind not found: the oclgrind tests are not registered")
endif()
