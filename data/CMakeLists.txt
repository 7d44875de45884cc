find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET GLOBAL sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET GLOBAL samplerate)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET GLOBAL fftw3f)
pkg_check_modules(AUBIO REQUIRED IMPORTED_TARGET GLOBAL aubio)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET GLOBAL assimp)
find_package(pugixml REQUIRED)
find_package(Threads REQUIRED)

add_library(gesturecl_data STATIC
    audio.cpp
    audio_stream.cpp
    features.cpp
    joint_map.cpp
    bvh.cpp
    rotation_bvh.cpp
    dataset.cpp
    dataset_cache.cpp
    motion.cpp
    motion_export.cpp
    phases.cpp
    synth/synth_corpus.cpp
    synth/synth_motion.cpp
    synth/synth_speech.cpp
    windows.cpp)
add_library(gesturecl::data ALIAS gesturecl_data)
target_compile_features(gesturecl_data PUBLIC cxx_std_17)
target_include_directories(gesturecl_data PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_data
    PUBLIC gesturecl::io gesturecl::config
    PRIVATE PkgConfig::SNDFILE PkgConfig::SAMPLERATE PkgConfig::FFTW3F PkgConfig::AUBIO PkgConfig::ASSIMP pugixml::pugixml Threads::Threads
            nlohmann_json::nlohmann_json
            gesturecl::warnings)
