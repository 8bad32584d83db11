#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace cellbench::kuka {

/// Splits a TCP byte stream into complete top-level XML records, the way EthernetKRL does: a
/// record is complete when its root element is closed (`<CbState .../>` or
/// `<CbState ...>...</CbState>`). Bytes between records (whitespace, newlines) are skipped. If a
/// record grows beyond `max_record` (EKI BUFFSIZE) the splitter reports overflow.
class XmlRecordSplitter {
 public:
  explicit XmlRecordSplitter(std::size_t max_record = 16384) : max_record_(max_record) {}

  void append(std::string_view bytes) { buf_.append(bytes); }
  /// The next complete record, if any.
  std::optional<std::string> next();
  /// True once a record exceeded max_record or the stream is not XML; the connection must be
  /// closed (as the KRC does when its buffer limit is exceeded).
  bool overflowed() const { return overflow_; }
  std::size_t buffered() const { return buf_.size(); }
  void clear() {
    buf_.clear();
    overflow_ = false;
  }

 private:
  std::string buf_;
  std::size_t max_record_;
  bool overflow_ = false;
};

}  // namespace cellbench::kuka
