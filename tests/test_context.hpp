// The device the tests run on: the selection of $GESTURECL_DEVICE, else the default device.
// One Context for the whole test process, so programs are built once per binary.
#pragma once

#include "backend/context.hpp"

namespace gesturecl::testing {

Context& test_context();

}  // namespace gesturecl::testing
