#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cellbench::sim_krc {

/// One <ELEMENT> of the SEND or RECEIVE list of RSI_EthernetConfig.xml.
struct RsiConfigElement {
  std::string tag;      ///< "DEF_RIst", "DEF_Delay", "DiL", "RKorr.X", "Stop", ...
  std::string type;     ///< BOOL, STRING, LONG, DOUBLE
  std::string indx;     ///< "INTERNAL" or channel 1..64
  bool holdon = false;  ///< RECEIVE: keep the last value when a reply is late (1) or reset (0)
};

/// The controller's RSI Ethernet object configuration (RSI_EthernetConfig.xml on the KRC).
struct RsiEthernetConfig {
  std::string ip_number = "127.0.0.1";  ///< where the controller sends (the PC)
  std::uint16_t port = 49152;
  std::string sentype = "ImFree";
  bool only_send = false;
  std::vector<RsiConfigElement> send;
  std::vector<RsiConfigElement> receive;

  /// Reads the file; throws std::runtime_error naming the file and the problem.
  static RsiEthernetConfig load_file(const std::string& path);
  /// Parses the XML text; `origin` names it in errors.
  static RsiEthernetConfig parse(const std::string& xml, const std::string& origin);
  /// The cellbench default: SEND RIst, RSol, AIPos, ASPos, Delay; RECEIVE RKorr.X..C HOLDON=1.
  static RsiEthernetConfig cellbench_default();
};

}  // namespace cellbench::sim_krc
