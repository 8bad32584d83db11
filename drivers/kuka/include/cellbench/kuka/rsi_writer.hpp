#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace cellbench::kuka {

/// What the controller's RSI RECEIVE section expects from us.
struct RsiWriterConfig {
  std::string sentype = "ImFree";        ///< must equal <SENTYPE> of RSI_EthernetConfig.xml
  std::string correction_tag = "RKorr";  ///< element name: RKorr, AKorr, AK, ... (empty: none)
  bool cartesian = true;                 ///< attributes X Y Z A B C (true) or A1..A6 (false)
  std::string stop_tag;  ///< element name of the optional Stop BOOL (empty: not sent)
  int decimals = 4;      ///< digits after the decimal point for corrections
};

/// Writes the `<Sen Type="...">` reply, e.g.
/// `<Sen Type="ImFree"><Stop>0</Stop><RKorr X="0.0000" ... C="0.0000"/><IPOC>762192</IPOC></Sen>`.
/// The constant parts are prepared once; write() only formats numbers with std::to_chars
/// (locale-independent, always '.') into the caller's buffer: no allocation, no exceptions.
class RsiWriter {
 public:
  static constexpr std::size_t kMaxReply = 1024;

  explicit RsiWriter(const RsiWriterConfig& config);

  /// Formats a reply echoing `ipoc`; returns its length, or 0 if `out` is too small.
  std::size_t write(std::uint64_t ipoc, const std::array<double, 6>& correction, bool stop,
                    std::span<char> out) const noexcept;

  const RsiWriterConfig& config() const { return config_; }

 private:
  RsiWriterConfig config_;
  std::string head_;                        // "<Sen Type=\"ImFree\">"
  std::array<std::string, 6> attr_prefix_;  // "<RKorr X=\"", "\" Y=\"", ...
};

}  // namespace cellbench::kuka
