#pragma once

#include <string_view>

#include "cellbench/kuka/rsi_state.hpp"

namespace cellbench::kuka {

/// Why a datagram was rejected (kOk when it was accepted).
enum class RsiParseStatus {
  kOk,
  kEmpty,          ///< nothing but whitespace
  kNotRob,         ///< the root element is not <Rob>
  kSyntax,         ///< not well-formed (bad tag, quote, nesting, trailing bytes)
  kTruncated,      ///< ended before </Rob>
  kBadNumber,      ///< a typed value is not a number
  kMissingIpoc,    ///< no <IPOC> (includes the empty first frame of RSI <= 2.3)
  kDuplicateIpoc,  ///< more than one <IPOC>
};

std::string_view to_string(RsiParseStatus s);

/// Parser for the controller's `<Rob Type="KUKA">...</Rob>` datagram.
///
/// Hand-written on purpose: it runs on the RSI reply thread every 4 ms and must not allocate or
/// throw (pugixml builds a DOM with heap pages per document; Expat needs a custom allocator). RSI
/// datagrams are a flat list of empty or text-only elements, which a small scanner covers
/// completely. Unlike fixed-prefix parsers (kroshu SDK) it accepts any element order, arbitrary
/// whitespace (the real capture has a double space in <Tech>), `Type` or `TYPE`, an optional XML
/// declaration, and keeps unknown elements by name. Numbers use std::from_chars (locale-free).
/// tests/drivers/kuka/rsi_parser_test.cpp checks it against pugixml on the same datagrams.
class RsiParser {
 public:
  /// Parses `datagram` into `out` (all fields reset first). Never allocates or throws.
  static RsiParseStatus parse(std::string_view datagram, RsiState& out) noexcept;
};

}  // namespace cellbench::kuka
