# io/: the ground floor: atomic files and the temp-file guard, safetensors, small-file reading,
# numbers in messages. Needs only the standard library (and nlohmann-json, header-only).
add_library(gesturecl_io STATIC
    atomic_file.cpp
    folder_lock.cpp
    resources.cpp
    safetensors.cpp
    text.cpp)
add_library(gesturecl::io ALIAS gesturecl_io)
target_compile_features(gesturecl_io PUBLIC cxx_std_17)
target_include_directories(gesturecl_io PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_io PRIVATE nlohmann_json::nlohmann_json gesturecl::warnings)
# Where an uninstalled binary finds configs/ and scripts/ (io/resources.hpp).
target_compile_definitions(gesturecl_io PRIVATE GESTURECL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                GESTURECL_BINARY_DIR="${PROJECT_BINARY_DIR}")
