#include "cellbench/tracker/transport.hpp"

namespace cellbench::tracker {

std::size_t Transport::drain(std::string& out) {
  std::size_t total = 0;
  for (;;) {
    const std::size_t n = read_some(out, 4096, std::chrono::milliseconds(0));
    if (n == 0) return total;
    total += n;
  }
}

}  // namespace cellbench::tracker
