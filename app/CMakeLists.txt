add_executable(gesturecl
    bench_command.cpp
    conformance_command.cpp
    devices_command.cpp
    eval_command.cpp
    generate_command.cpp
    init_command.cpp
    inspect_command.cpp
    main.cpp
    motion_input.cpp
    prepare_command.cpp
    render_command.cpp
    smoke_command.cpp
    synth_command.cpp
    train_command.cpp
    tune_command.cpp
    view_command.cpp)
# The viewer page (app/viewer.html), embedded as a string; editing it reconfigures.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/viewer.html" GESTURECL_VIEWER_HTML)
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/viewer_html.hpp"
     "// Generated from app/viewer.html by app/CMakeLists.txt.\n#pragma once\n"
     "static const char* const kViewerHtml = R\"GESTURECL_VIEWER(${GESTURECL_VIEWER_HTML})GESTURECL_VIEWER\";\n")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/viewer.html")
target_include_directories(gesturecl PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
target_compile_features(gesturecl PRIVATE cxx_std_17)
target_compile_definitions(gesturecl PRIVATE GESTURECL_VERSION="${PROJECT_VERSION}")
target_link_libraries(gesturecl PRIVATE gesturecl::eval gesturecl::train gesturecl::conformance gesturecl::tune CLI11::CLI11 nlohmann_json::nlohmann_json gesturecl::warnings)
# The binary lands at build/gesturecl, the path the README uses.
set_target_properties(gesturecl PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
