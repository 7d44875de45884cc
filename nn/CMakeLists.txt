add_library(gesturecl_nn STATIC
    batchnorm.cpp
    dense.cpp
    dropout.cpp
    gemm.cpp
    gru.cpp
    loss.cpp
    lstm.cpp
    minibatch.cpp
    optim.cpp
    recurrent.cpp
    reduce.cpp
    sequence_ops.cpp
    softmax.cpp
    safetensors.cpp
    tensor_ops.cpp)
add_library(gesturecl::nn ALIAS gesturecl_nn)
target_compile_features(gesturecl_nn PUBLIC cxx_std_17)
target_link_libraries(gesturecl_nn PUBLIC gesturecl::backend PRIVATE nlohmann_json::nlohmann_json gesturecl::warnings)
