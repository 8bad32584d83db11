#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace cellbench::kuka {

/// One element/attribute of a `<Rob>` datagram that the parser has no typed slot for (for example
/// `<Tech C11="..."/>`, `<DiL>0</DiL>`, `<Digout o1="0"/>`, `<Source1>-19.8</Source1>`). Stored in
/// fixed-size buffers so that parsing never allocates; names or values longer than the buffers
/// are truncated and flagged.
struct RsiExtra {
  static constexpr std::size_t kNameSize = 24;
  static constexpr std::size_t kTextSize = 32;
  std::array<char, kNameSize> element{};    ///< NUL-terminated element name
  std::array<char, kNameSize> attribute{};  ///< NUL-terminated attribute name, empty for text
  std::array<char, kTextSize> text{};       ///< NUL-terminated raw value text
  bool truncated = false;                   ///< a name or the value did not fit

  std::string_view element_name() const { return element.data(); }
  std::string_view attribute_name() const { return attribute.data(); }
  std::string_view value_text() const { return text.data(); }
};

/// A typed `<Rob>` state as the controller sent it, plus the host receive time. Fixed size, no
/// heap: it is filled on the RSI reply thread and copied through a lock-free ring.
///
/// Cartesian arrays hold X, Y, Z [mm], A, B, C [deg] (KUKA: R = Rz(A) Ry(B) Rx(C)); axis arrays
/// hold A1..A6 (or E1..E6) in deg (mm for linear axes).
struct RsiState {
  static constexpr std::size_t kMaxExtras = 64;  // an ETHERNET object has at most 64 channels

  /// Bits of `present`: which typed elements the datagram carried.
  enum Field : std::uint32_t {
    kRIst = 1u << 0,
    kRSol = 1u << 1,
    kAIPos = 1u << 2,
    kASPos = 1u << 3,
    kEIPos = 1u << 4,
    kESPos = 1u << 5,
    kMACur = 1u << 6,
    kDelay = 1u << 7,
    kIpoc = 1u << 8,
  };

  std::uint64_t ipoc = 0;              ///< controller timestamp [ms], echoed unchanged
  std::int64_t t_host_ns = 0;          ///< host CLOCK_MONOTONIC receive time [ns]
  std::uint32_t present = 0;           ///< Field bits
  std::int64_t delay = 0;              ///< <Delay D>: consecutive late replies seen by the KRC
  std::array<double, 6> r_ist{};       ///< <RIst X Y Z A B C>: Cartesian actual
  std::array<double, 6> r_sol{};       ///< <RSol ...>: Cartesian setpoint
  std::array<double, 6> ai_pos_deg{};  ///< <AIPos A1..A6>: axis actual
  std::array<double, 6> as_pos_deg{};  ///< <ASPos A1..A6>: axis setpoint
  std::array<double, 6> ei_pos{};      ///< <EIPos E1..E6>: external axes actual
  std::array<double, 6> es_pos{};      ///< <ESPos E1..E6>: external axes setpoint
  std::array<double, 6> ma_cur{};      ///< <MACur A1..A6>: motor currents
  bool root_type_kuka = false;         ///< root `Type`/`TYPE` attribute was "KUKA"
  std::uint16_t extra_count = 0;       ///< valid entries in `extras`
  bool extras_overflow = false;        ///< more than kMaxExtras unknown values (rest dropped)
  std::array<RsiExtra, kMaxExtras> extras{};

  bool has(Field f) const { return (present & f) != 0; }

  /// The first extra with this element (and attribute, empty for element text), or nullptr.
  const RsiExtra* find_extra(std::string_view element, std::string_view attribute = {}) const;
};

}  // namespace cellbench::kuka
