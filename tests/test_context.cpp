#include "tests/test_context.hpp"

#include <iostream>

namespace gesturecl::testing {

Context& test_context() {
  // Deliberately never destroyed: releasing OpenCL objects from static destructors runs after
  // some drivers (oclgrind) have torn themselves down, and crashes at exit.
  static Context* ctx = [] {
    auto* c = new Context(select_device_from_env());
    std::cerr << "[gesturecl] tests run on " << c->device().label() << "\n";
    return c;
  }();
  return *ctx;
}

}  // namespace gesturecl::testing
