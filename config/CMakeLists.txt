# config/: the TOML config (parse, validate, defaults; toml++ reads it), the joint maps, and the
# settings structs every room below train/ shares (networks, features, the model skeleton).
add_library(gesturecl_config STATIC
    config.cpp)
add_library(gesturecl::config ALIAS gesturecl_config)
target_compile_features(gesturecl_config PUBLIC cxx_std_17)
target_include_directories(gesturecl_config PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_config PUBLIC gesturecl::io PRIVATE tomlplusplus::tomlplusplus gesturecl::warnings)
