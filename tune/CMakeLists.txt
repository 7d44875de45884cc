# tune/: `gesturecl tune` (the search over the kernels' parameters, checked against the
# conformance references) and the per-device tuning file every command reads.
add_library(gesturecl_tune STATIC tuner.cpp tuning_file.cpp)
add_library(gesturecl::tune ALIAS gesturecl_tune)
target_compile_features(gesturecl_tune PUBLIC cxx_std_17)
target_include_directories(gesturecl_tune PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_tune PUBLIC gesturecl::conformance gesturecl::io
                      PRIVATE nlohmann_json::nlohmann_json gesturecl::warnings)
