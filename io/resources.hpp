// Where the files that come with gesturecl are: "configs" (the TOML configs and
// joint_maps/) and "scripts" (plots.py, render.py).
//
// - $GESTURECL_DATA_DIR/NAME, when that variable is set;
// - a binary in the build tree it was built in (build/gesturecl, the tests): the source tree's
//   NAME folder;
// - otherwise an installed binary, PREFIX/bin/gesturecl: PREFIX/share/gesturecl/NAME
//   (cmake --install puts them there), found from the binary's own path, so the install can
//   move and the source tree can be gone.
// Throws io::InputError naming where it looked when the folder is missing.
#pragma once

#include <string>

namespace gesturecl::io {

std::string resource_dir(const std::string& name);

// The folder of the running binary (/proc/self/exe), without a trailing slash.
std::string executable_dir();

}  // namespace gesturecl::io
