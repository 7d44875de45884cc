#include "backend/verbosity.hpp"

#include <atomic>

namespace gesturecl {

namespace {
std::atomic<Verbosity> g_verbosity{Verbosity::Normal};
}  // namespace

void set_verbosity(Verbosity v) { g_verbosity.store(v); }
Verbosity verbosity() { return g_verbosity.load(); }

}  // namespace gesturecl
