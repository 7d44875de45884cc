#include "nn/networks/network.hpp"

namespace gesturecl::nn {

std::size_t Network::parameter_count() {
  std::size_t n = 0;
  for (Param* p : params()) n += p->count();
  return n;
}

}  // namespace gesturecl::nn
