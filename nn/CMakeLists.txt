# nn/: layers/ (a layer's forward and backward over the kernels; parameters, initialisation),
# ops/ (GEMM, tensor and sequence helpers, reductions), optim/ (the optimizers), networks/ (the
# six networks and their config), checkpoint (the networks in a safetensors file,
# io/safetensors.hpp), replicas (the data-parallel interface). One library.
add_library(gesturecl_nn STATIC
    layers/batchnorm.cpp
    layers/dense.cpp
    layers/dropout.cpp
    layers/gru.cpp
    layers/init.cpp
    layers/loss.cpp
    layers/lstm.cpp
    layers/minibatch.cpp
    layers/recurrent.cpp
    layers/softmax.cpp
    ops/gemm.cpp
    ops/reduce.cpp
    ops/sequence_ops.cpp
    ops/tensor_ops.cpp
    optim/optim.cpp
    networks/discriminator_inputs.cpp
    networks/generator.cpp
    networks/minibatch_discriminator.cpp
    networks/motion_discriminator.cpp
    networks/network.cpp
    networks/networks.cpp
    networks/phase_classifier.cpp
    networks/phase_discriminator.cpp
    checkpoint.cpp
)
add_library(gesturecl::nn ALIAS gesturecl_nn)
target_compile_features(gesturecl_nn PUBLIC cxx_std_17)
target_link_libraries(gesturecl_nn PUBLIC gesturecl::backend gesturecl::io gesturecl::config PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen gesturecl::warnings)
