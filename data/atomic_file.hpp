// Writing a file so that a reader never sees it half written, and a failed write (a full disk,
// no permission) loses nothing: the bytes go to PATH.tmp, which is renamed over PATH only once
// complete; on failure PATH.tmp is removed and PATH, if it existed, is untouched. Throws
// DataError naming the file and why. (Checkpoints do the same in nn/safetensors.cpp, which
// sits below data/.)
#pragma once

#include <string>

namespace gesturecl::data {

void write_file_atomic(const std::string& path, const std::string& bytes);

}  // namespace gesturecl::data
