#include "cellbench/daemon/line_framer.hpp"

namespace cellbench::daemon {

void LineFramer::feed(std::string_view data, const std::function<void(std::string_view)>& on_line,
                      const std::function<void()>& on_oversized) {
  while (!data.empty()) {
    const std::size_t nl = data.find('\n');
    const std::string_view part = data.substr(0, nl);
    if (!discarding_) {
      // One byte of slack for a '\r' that the '\n' may follow; checked exactly below.
      if (line_.size() + part.size() > max_ + 1) {
        discarding_ = true;
        line_.clear();
        on_oversized();
      } else {
        line_.append(part);
      }
    }
    if (nl == std::string_view::npos) return;
    data.remove_prefix(nl + 1);
    if (discarding_) {
      discarding_ = false;
      continue;
    }
    std::string_view line(line_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > max_) {
      on_oversized();
    } else {
      on_line(line);
    }
    line_.clear();
  }
}

}  // namespace cellbench::daemon
