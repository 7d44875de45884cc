# The host references (reference/, double precision) and the comparison rule that the test
# suites and `gesturecl conformance` share, and the conformance runner itself.
add_library(gesturecl_conformance STATIC compare.cpp conformance.cpp)
add_library(gesturecl::conformance ALIAS gesturecl_conformance)
target_compile_features(gesturecl_conformance PUBLIC cxx_std_17)
target_include_directories(gesturecl_conformance PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_conformance PUBLIC gesturecl::nn
                      PRIVATE nlohmann_json::nlohmann_json gesturecl::warnings)
