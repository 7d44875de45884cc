# eval/: a finished run measured on held-out data (gesturecl eval): the window view and the
# output view through the generation path training validates with (eval/held_out.hpp).
add_library(gesturecl_eval STATIC
    evaluate.cpp
    generate.cpp
    held_out.cpp
    stream.cpp
    motion_metrics.cpp)
add_library(gesturecl::eval ALIAS gesturecl_eval)
target_compile_features(gesturecl_eval PUBLIC cxx_std_17)
target_include_directories(gesturecl_eval PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_eval PUBLIC gesturecl::train PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen gesturecl::warnings)
