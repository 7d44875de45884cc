// The table that cmake/EmbedKernels.cmake generates (embedded_kernels.cpp in the build folder).
// Use backend/kernel_source.hpp instead of this header.
#pragma once

#include <cstddef>

namespace gesturecl::embedded {

struct KernelFile {
  const char* name;  // file name inside kernels/, e.g. "gemm.cl"
  const char* text;  // NUL-terminated source
};

extern const KernelFile kernel_files[];
extern const std::size_t kernel_file_count;

}  // namespace gesturecl::embedded
