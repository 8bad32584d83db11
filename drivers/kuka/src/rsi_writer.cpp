#include "cellbench/kuka/rsi_writer.hpp"

#include <charconv>
#include <cstring>
#include <stdexcept>
#include <string_view>

namespace cellbench::kuka {
namespace {

bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

class Out {
 public:
  explicit Out(std::span<char> buf) : buf_(buf) {}
  void put(std::string_view s) noexcept {
    if (!ok_ || s.size() > buf_.size() - n_) {
      ok_ = false;
      return;
    }
    std::memcpy(buf_.data() + n_, s.data(), s.size());
    n_ += s.size();
  }
  void put_fixed(double v, int decimals) noexcept {
    if (!ok_) return;
    if (v == 0.0) v = 0.0;  // no "-0.0000"
    const auto [p, ec] = std::to_chars(buf_.data() + n_, buf_.data() + buf_.size(), v,
                                       std::chars_format::fixed, decimals);
    if (ec != std::errc()) {
      ok_ = false;
      return;
    }
    n_ = static_cast<std::size_t>(p - buf_.data());
  }
  void put_uint(std::uint64_t v) noexcept {
    if (!ok_) return;
    const auto [p, ec] = std::to_chars(buf_.data() + n_, buf_.data() + buf_.size(), v);
    if (ec != std::errc()) {
      ok_ = false;
      return;
    }
    n_ = static_cast<std::size_t>(p - buf_.data());
  }
  std::size_t size() const { return ok_ ? n_ : 0; }

 private:
  std::span<char> buf_;
  std::size_t n_ = 0;
  bool ok_ = true;
};

}  // namespace

RsiWriter::RsiWriter(const RsiWriterConfig& config) : config_(config) {
  if (!valid_name(config_.sentype)) {
    throw std::invalid_argument("RSI SENTYPE must be a non-empty XML name, got '" +
                                config_.sentype + "'");
  }
  if (!config_.correction_tag.empty() && !valid_name(config_.correction_tag)) {
    throw std::invalid_argument("RSI correction tag is not an XML name: '" +
                                config_.correction_tag + "'");
  }
  if (!config_.stop_tag.empty() && !valid_name(config_.stop_tag)) {
    throw std::invalid_argument("RSI stop tag is not an XML name: '" + config_.stop_tag + "'");
  }
  if (config_.decimals < 0 || config_.decimals > 9) {
    throw std::invalid_argument("RSI reply decimals must be 0..9");
  }
  head_ = "<Sen Type=\"" + config_.sentype + "\">";
  static constexpr const char* kCart[6] = {"X", "Y", "Z", "A", "B", "C"};
  static constexpr const char* kAxes[6] = {"A1", "A2", "A3", "A4", "A5", "A6"};
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string attr = config_.cartesian ? kCart[i] : kAxes[i];
    attr_prefix_[i] = (i == 0 ? "<" + config_.correction_tag + " " : "\" ") + attr + "=\"";
  }
}

std::size_t RsiWriter::write(std::uint64_t ipoc, const std::array<double, 6>& correction, bool stop,
                             std::span<char> out) const noexcept {
  Out o(out);
  o.put(head_);
  if (!config_.stop_tag.empty()) {
    o.put("<");
    o.put(config_.stop_tag);
    o.put(stop ? ">1</" : ">0</");
    o.put(config_.stop_tag);
    o.put(">");
  }
  if (!config_.correction_tag.empty()) {
    for (std::size_t i = 0; i < 6; ++i) {
      o.put(attr_prefix_[i]);
      o.put_fixed(correction[i], config_.decimals);
    }
    o.put("\"/>");
  }
  o.put("<IPOC>");
  o.put_uint(ipoc);
  o.put("</IPOC></Sen>");
  return o.size();
}

}  // namespace cellbench::kuka
