# Every kernel file, listed explicitly; they are embedded into gesturecl_backend.
set(GESTURECL_KERNEL_FILES
    ${CMAKE_CURRENT_SOURCE_DIR}/smoke.cl
    PARENT_SCOPE)
