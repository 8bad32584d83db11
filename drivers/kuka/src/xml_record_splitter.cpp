#include "cellbench/kuka/xml_record_splitter.hpp"

namespace cellbench::kuka {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

}  // namespace

std::optional<std::string> XmlRecordSplitter::next() {
  if (overflow_) return std::nullopt;
  for (;;) {
    std::size_t i = 0;
    while (i < buf_.size() && is_space(buf_[i])) ++i;
    buf_.erase(0, i);
    if (buf_.empty()) return std::nullopt;
    if (buf_[0] != '<') {
      overflow_ = true;  // not XML: the stream cannot be resynchronised
      return std::nullopt;
    }
    if (buf_.size() >= 2 && buf_[1] == '?') {  // XML declaration between records
      const auto e = buf_.find("?>");
      if (e == std::string::npos) break;
      buf_.erase(0, e + 2);
      continue;
    }
    // Root name.
    std::size_t n = 1;
    while (n < buf_.size() && !is_space(buf_[n]) && buf_[n] != '/' && buf_[n] != '>') ++n;
    if (n == buf_.size()) break;
    const std::string name = buf_.substr(1, n - 1);
    if (name.empty()) {
      overflow_ = true;
      return std::nullopt;
    }
    // End of the start tag, outside quotes.
    char quote = 0;
    std::size_t k = n;
    for (; k < buf_.size(); ++k) {
      const char c = buf_[k];
      if (quote != 0) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '>') {
        break;
      }
    }
    if (k == buf_.size()) break;
    std::size_t end = std::string::npos;
    if (buf_[k - 1] == '/') {
      end = k + 1;
    } else {
      const std::string close = "</" + name;
      std::size_t from = k + 1;
      for (;;) {
        const auto c = buf_.find(close, from);
        if (c == std::string::npos) break;
        std::size_t j = c + close.size();
        while (j < buf_.size() && is_space(buf_[j])) ++j;
        if (j < buf_.size() && buf_[j] == '>') {
          end = j + 1;
          break;
        }
        if (j == buf_.size()) break;
        from = c + 1;
      }
    }
    if (end == std::string::npos) break;
    if (end > max_record_) {
      // Too long even though complete: the same as when it arrives in pieces (below).
      overflow_ = true;
      return std::nullopt;
    }
    std::string record = buf_.substr(0, end);
    buf_.erase(0, end);
    return record;
  }
  if (buf_.size() > max_record_) overflow_ = true;
  return std::nullopt;
}

}  // namespace cellbench::kuka
