add_executable(gesturecl
    bench_command.cpp
    devices_command.cpp
    eval_command.cpp
    generate_command.cpp
    init_command.cpp
    inspect_command.cpp
    main.cpp
    prepare_command.cpp
    smoke_command.cpp
    synth_command.cpp
    train_command.cpp)
target_compile_features(gesturecl PRIVATE cxx_std_17)
target_compile_definitions(gesturecl PRIVATE GESTURECL_VERSION="${PROJECT_VERSION}")
target_link_libraries(gesturecl PRIVATE gesturecl::train CLI11::CLI11 nlohmann_json::nlohmann_json gesturecl::warnings)
# The binary lands at build/gesturecl, the path the README uses.
set_target_properties(gesturecl PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
