// How much the program says beyond its results: set once by the command line (--quiet,
// --verbose), read by the layers that report (the backend's kernel builds, training's
// progress). Errors and warnings are printed at every level.
#pragma once

namespace gesturecl {

enum class Verbosity { Quiet, Normal, Verbose };

void set_verbosity(Verbosity v);
Verbosity verbosity();

}  // namespace gesturecl
