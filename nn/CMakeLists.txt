add_library(gesturecl_nn STATIC
    batchnorm.cpp
    checkpoint.cpp
    dense.cpp
    discriminator_inputs.cpp
    dropout.cpp
    gemm.cpp
    generator.cpp
    gru.cpp
    init.cpp
    loss.cpp
    lstm.cpp
    minibatch.cpp
    minibatch_discriminator.cpp
    motion_discriminator.cpp
    network.cpp
    networks.cpp
    optim.cpp
    phase_classifier.cpp
    phase_discriminator.cpp
    recurrent.cpp
    reduce.cpp
    sequence_ops.cpp
    softmax.cpp
    safetensors.cpp
    tensor_ops.cpp)
add_library(gesturecl::nn ALIAS gesturecl_nn)
target_compile_features(gesturecl_nn PUBLIC cxx_std_17)
target_link_libraries(gesturecl_nn PUBLIC gesturecl::backend PRIVATE gesturecl::data nlohmann_json::nlohmann_json Eigen3::Eigen gesturecl::warnings)
