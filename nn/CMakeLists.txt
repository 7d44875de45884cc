add_library(gesturecl_nn STATIC
    dropout.cpp
    gemm.cpp
    gru.cpp
    lstm.cpp
    minibatch.cpp
    recurrent.cpp
    safetensors.cpp
    tensor_ops.cpp)
add_library(gesturecl::nn ALIAS gesturecl_nn)
target_compile_features(gesturecl_nn PUBLIC cxx_std_17)
target_link_libraries(gesturecl_nn PUBLIC gesturecl::backend PRIVATE nlohmann_json::nlohmann_json gesturecl::warnings)
