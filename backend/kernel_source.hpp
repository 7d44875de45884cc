// Kernel sources (.cl files of kernels/). They are embedded into the binary at build time
// (cmake/EmbedKernels.cmake); when GESTURECL_KERNEL_DIR is set, they are read from that folder
// instead, so kernel work needs no rebuild of the host code.
#pragma once

#include <string>
#include <vector>

namespace gesturecl {

// The text of one kernel file, e.g. kernel_source("gemm.cl"). Throws BackendError naming the
// file and the folder (or listing the embedded files) when it does not exist.
std::string kernel_source(const std::string& file);

// The names of the embedded kernel files, in build order.
std::vector<std::string> embedded_kernel_files();

}  // namespace gesturecl
