#include "cellbench/tracker/ndi_messages.hpp"

#include <array>
#include <cstdio>
#include <string_view>
#include <utility>

namespace cellbench::tracker {
namespace {

// Wording after ndicapi.h's ndiErrorString and the NDI API guides.
constexpr std::pair<std::uint8_t, std::string_view> kErrors[] = {
    {0x01, "Invalid command"},
    {0x02, "Command too long"},
    {0x03, "Command too short"},
    {0x04, "Invalid CRC calculated for command"},
    {0x05, "Time-out on command execution"},
    {0x06, "Unable to set up new communication parameters"},
    {0x07, "Incorrect number of command parameters"},
    {0x08, "Invalid port handle selected"},
    {0x09, "Invalid tracking priority selected (must be S, D or B)"},
    {0x0A, "Invalid LED selected"},
    {0x0B, "Invalid LED state selected (must be B, F or S)"},
    {0x0C, "Command is invalid while in the current mode"},
    {0x0D, "No tool assigned to the selected port handle"},
    {0x0E, "Selected port handle not initialized"},
    {0x0F, "Selected port handle not enabled"},
    {0x10, "System not initialized"},
    {0x11, "Unable to stop tracking"},
    {0x12, "Unable to start tracking"},
    {0x13, "Unable to initialize Tool-in-Port"},
    {0x14, "Invalid Position Sensor characterization parameters"},
    {0x15, "Unable to initialize the Measurement System"},
    {0x16, "Unable to start diagnostic mode"},
    {0x17, "Unable to stop diagnostic mode"},
    {0x18, "Unable to determine environmental infrared interference"},
    {0x19, "Unable to read device's firmware version information"},
    {0x1A, "Internal Measurement System error"},
    {0x1B, "Unable to initialize for environmental infrared diagnostics"},
    {0x1C, "Unable to set marker firing signature"},
    {0x1D, "Unable to search for SROM IDs"},
    {0x1E, "Unable to read SROM data"},
    {0x1F, "Unable to write SROM data"},
    {0x20, "Unable to select SROM"},
    {0x21, "Unable to perform tool current test"},
    {0x22, "Enabled tools are not supported by the selected volume"},
    {0x23, "Command parameter out of range"},
    {0x24, "Unable to select volume"},
    {0x25, "Unable to determine the system's supported features"},
    {0x28, "Too many tools are enabled"},
    {0x2A, "No memory available for dynamic allocation"},
    {0x2B, "Requested port handle has not been allocated"},
    {0x2C, "Requested port handle has become unoccupied"},
    {0x2D, "All handles have been allocated"},
    {0x2E, "Incompatible firmware versions"},
    {0x2F, "Invalid port description"},
    {0x30, "Requested port is already assigned a port handle"},
    {0xF1, "Too much environmental infrared"},
};

constexpr std::string_view kWarnings[] = {
    "warning",
    "Possible hardware fault",
    "The tool violates unique geometry constraints",
    "The tool is incompatible with other loaded tools",
    "The tool is incompatible with other loaded tools and violates design constraints",
    "The tool does not specify a marker wavelength; the system uses the default",
};

std::string hex_code(unsigned code) {
  std::array<char, 8> b{};
  std::snprintf(b.data(), b.size(), "0x%02X", code);
  return b.data();
}

template <typename Word, std::size_t N>
std::string bits(Word status, const std::array<std::string_view, N>& names) {
  std::string s;
  for (std::size_t i = 0; i < N; ++i) {
    if ((status >> i) & 1U) {
      if (!s.empty()) s += ", ";
      s += names[i];
    }
  }
  return s.empty() ? "none" : s;
}

}  // namespace

std::string ndi_error_message(std::uint8_t code) {
  for (const auto& [c, text] : kErrors) {
    if (c == code) return hex_code(code) + " " + std::string(text);
  }
  return hex_code(code) + " unknown device error (see the NDI API guide)";
}

std::string ndi_warning_message(std::uint8_t code) {
  if (code < std::size(kWarnings)) return hex_code(code) + " " + std::string(kWarnings[code]);
  return hex_code(code) + " unknown device warning";
}

std::string describe_system_status(std::uint16_t status) {
  static constexpr std::array<std::string_view, 8> kNames = {
      "comm sync error",  "too much external IR", "comm CRC error", "recoverable comm error",
      "hardware failure", "hardware change",      "port occupied",  "port unoccupied"};
  return bits(status, kNames);
}

std::string describe_port_status(std::uint32_t status) {
  static constexpr std::array<std::string_view, 8> kNames = {
      "occupied",    "switch 1", "switch 2",      "switch 3",
      "initialised", "enabled",  "out of volume", "partially in volume"};
  return bits(status, kNames);
}

}  // namespace cellbench::tracker
