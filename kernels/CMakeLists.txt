# Every kernel file, listed explicitly; they are embedded into gesturecl_backend.
set(GESTURECL_KERNEL_FILES
    ${CMAKE_CURRENT_SOURCE_DIR}/dropout.cl
    ${CMAKE_CURRENT_SOURCE_DIR}/gemm.cl
    ${CMAKE_CURRENT_SOURCE_DIR}/gru.cl
    ${CMAKE_CURRENT_SOURCE_DIR}/lstm.cl
    ${CMAKE_CURRENT_SOURCE_DIR}/minibatch.cl
    ${CMAKE_CURRENT_SOURCE_DIR}/philox.cl
    ${CMAKE_CURRENT_SOURCE_DIR}/rnn.cl
    ${CMAKE_CURRENT_SOURCE_DIR}/smoke.cl
    ${CMAKE_CURRENT_SOURCE_DIR}/tensor.cl
    PARENT_SCOPE)
