#pragma once
// Writes a parsed TrackingReply back in the TX (ASCII) or BX (binary) wire layout for the given
// reply options, so the fuzz targets can check parse -> write -> parse. It follows the layouts of
// docs/tracker.md (the parsers' reference) and the simulated tracker; the 0x0002 tool-info fields
// the parsers skip are written as zeros.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "cellbench/tracker/crc16.hpp"
#include "cellbench/tracker/reply_options.hpp"
#include "cellbench/tracker/tracking_reply.hpp"

namespace cellbench::fuzz {

inline void put_hex(std::string& s, std::uint32_t v, int digits) {
  char b[16];
  std::snprintf(b, sizeof b, "%0*X", digits, v);
  s += b;
}

/// Sign + `digits` digits of round(v * scale); v came from such a field, so it fits.
inline void put_fixed(std::string& s, double v, int digits, double scale) {
  const auto n = static_cast<long long>(std::llround(v * scale));
  s += n < 0 ? '-' : '+';
  char b[24];
  std::snprintf(b, sizeof b, "%0*lld", digits, n < 0 ? -n : n);
  s += b;
}

inline void put_markers_tx(std::string& s, const std::vector<tracker::MarkerPosition>& m,
                           bool all_reported) {
  put_hex(s, static_cast<std::uint32_t>(m.size()), 2);
  const std::size_t chars = (m.size() + 3) / 4;
  const std::size_t pad = chars * 4 - m.size();
  for (std::size_t c = 0; c < chars; ++c) {
    std::uint32_t nibble = 0;
    for (std::size_t b = 0; b < 4; ++b) {
      const std::size_t bit = c * 4 + b;
      nibble <<= 1U;
      if (bit >= pad && m[bit - pad].out_of_volume) nibble |= 1U;
    }
    put_hex(s, nibble, 1);
  }
  for (const auto& p : m) {
    if (!all_reported && p.out_of_volume) continue;
    for (double c : p.p_mm) put_fixed(s, c, 6, 100.0);
  }
}

/// The TX reply (payload + CRC + CR) for `r` under `options`.
inline std::string write_tx(const tracker::TrackingReply& r, std::uint16_t options) {
  namespace opt = tracker::reply_option;
  const bool all = (options & opt::kNotNormallyReported) != 0;
  std::string s;
  put_hex(s, static_cast<std::uint32_t>(r.tools.size()), 2);
  for (const auto& t : r.tools) {
    put_hex(s, t.handle, 2);
    switch (t.status) {
      case tracker::ToolStatus::kValid:
        for (double c : t.q_tracker_tool) put_fixed(s, c, 5, 10000.0);
        for (double c : t.p_tracker_tool_mm) put_fixed(s, c, 6, 100.0);
        put_fixed(s, t.rms_mm, 5, 10000.0);
        break;
      case tracker::ToolStatus::kMissing:
        s += "MISSING";
        break;
      case tracker::ToolStatus::kDisabled:
        s += "DISABLED";
        break;
      case tracker::ToolStatus::kUnoccupied:
        s += "UNOCCUPIED";
        break;
    }
    if (t.has_frame) {
      put_hex(s, t.port_status, 8);
      put_hex(s, t.frame, 8);
      if ((options & opt::kToolInfo) != 0) s += std::string(20, '0');
      if ((options & opt::kSingleStray) != 0) {
        if (t.has_single_stray) {
          for (double c : t.single_stray_mm) put_fixed(s, c, 6, 100.0);
        } else {
          s += "MISSING";
        }
      }
      if ((options & opt::kMarkers) != 0) put_markers_tx(s, t.markers, all);
    }
    s += '\n';
  }
  if ((options & opt::kPassiveStray) != 0) put_markers_tx(s, r.strays, all);
  put_hex(s, r.system_status, 4);
  put_hex(s, tracker::crc16(s), 4);
  s += '\r';
  return s;
}

inline void put_u8(std::string& s, unsigned v) { s += static_cast<char>(v & 0xFFU); }
inline void put_u16(std::string& s, unsigned v) {
  put_u8(s, v);
  put_u8(s, v >> 8U);
}
inline void put_u32(std::string& s, std::uint32_t v) {
  put_u16(s, v & 0xFFFFU);
  put_u16(s, v >> 16U);
}
inline void put_f32(std::string& s, double v) {
  const auto f = static_cast<float>(v);
  std::uint32_t b = 0;
  std::memcpy(&b, &f, 4);
  put_u32(s, b);
}

inline void put_markers_bx(std::string& s, const std::vector<tracker::MarkerPosition>& m) {
  put_u8(s, static_cast<unsigned>(m.size()));
  for (std::size_t b = 0; b < (m.size() + 7) / 8; ++b) {
    unsigned byte = 0;
    for (std::size_t i = 0; i < 8 && b * 8 + i < m.size(); ++i) {
      if (m[b * 8 + i].out_of_volume) byte |= 1U << i;
    }
    put_u8(s, byte);
  }
  for (const auto& p : m) {
    for (double c : p.p_mm) put_f32(s, c);
  }
}

/// Wraps a BX body: C4 A5, u16le length, u16le header CRC, body, u16le body CRC.
inline std::string bx_frame(const std::string& body) {
  std::string f;
  put_u8(f, 0xC4U);
  put_u8(f, 0xA5U);
  put_u16(f, static_cast<unsigned>(body.size()));
  put_u16(f, tracker::crc16(f));
  f += body;
  put_u16(f, tracker::crc16(body));
  return f;
}

/// The BX reply for `r` under `options` (a record the parser read as disabled has no fields).
inline std::string write_bx(const tracker::TrackingReply& r, std::uint16_t options) {
  namespace opt = tracker::reply_option;
  std::string b;
  put_u8(b, static_cast<unsigned>(r.tools.size()));
  for (const auto& t : r.tools) {
    put_u8(b, t.handle);
    if (t.status == tracker::ToolStatus::kDisabled) {
      put_u8(b, 0x04U);
      continue;
    }
    put_u8(b, t.status == tracker::ToolStatus::kValid ? 0x01U : 0x02U);
    if (t.status == tracker::ToolStatus::kValid) {
      for (double c : t.q_tracker_tool) put_f32(b, c);
      for (double c : t.p_tracker_tool_mm) put_f32(b, c);
      put_f32(b, t.rms_mm);
    }
    put_u32(b, t.port_status);
    put_u32(b, t.frame);
    if ((options & opt::kToolInfo) != 0) b += std::string(11, '\0');
    if ((options & opt::kSingleStray) != 0) {
      put_u8(b, t.has_single_stray ? 0x01U : 0x00U);
      if (t.has_single_stray) {
        for (double c : t.single_stray_mm) put_f32(b, c);
      }
    }
    if ((options & opt::kMarkers) != 0) put_markers_bx(b, t.markers);
  }
  if ((options & opt::kPassiveStray) != 0) put_markers_bx(b, r.strays);
  put_u16(b, r.system_status);
  return bx_frame(b);
}

/// The supported option sets: bit 0x0001 always, the others from `bits`.
inline std::uint16_t options_from(std::uint8_t bits) {
  namespace opt = tracker::reply_option;
  std::uint16_t o = opt::kTransforms;
  if ((bits & 0x01U) != 0) o |= opt::kToolInfo;
  if ((bits & 0x02U) != 0) o |= opt::kSingleStray;
  if ((bits & 0x04U) != 0) o |= opt::kMarkers;
  if ((bits & 0x08U) != 0) o |= opt::kNotNormallyReported;
  if ((bits & 0x10U) != 0) o |= opt::kPassiveStray;
  return o;
}

/// Field-by-field equality of two parsed replies (NaN equals NaN).
inline bool same_reply(const tracker::TrackingReply& a, const tracker::TrackingReply& b) {
  const auto same3 = [](const std::array<double, 3>& x, const std::array<double, 3>& y) {
    return same(x[0], y[0]) && same(x[1], y[1]) && same(x[2], y[2]);
  };
  const auto same_markers = [&](const std::vector<tracker::MarkerPosition>& x,
                                const std::vector<tracker::MarkerPosition>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (x[i].out_of_volume != y[i].out_of_volume || x[i].has_position != y[i].has_position ||
          !same3(x[i].p_mm, y[i].p_mm)) {
        return false;
      }
    }
    return true;
  };
  if (a.tools.size() != b.tools.size() || a.system_status != b.system_status ||
      !same_markers(a.strays, b.strays)) {
    return false;
  }
  for (std::size_t i = 0; i < a.tools.size(); ++i) {
    const auto& x = a.tools[i];
    const auto& y = b.tools[i];
    for (std::size_t k = 0; k < 4; ++k) {
      if (!same(x.q_tracker_tool[k], y.q_tracker_tool[k])) return false;
    }
    if (x.handle != y.handle || x.status != y.status ||
        !same3(x.p_tracker_tool_mm, y.p_tracker_tool_mm) || !same(x.rms_mm, y.rms_mm) ||
        x.port_status != y.port_status || x.frame != y.frame || x.has_frame != y.has_frame ||
        x.has_single_stray != y.has_single_stray ||
        (x.has_single_stray && !same3(x.single_stray_mm, y.single_stray_mm)) ||
        !same_markers(x.markers, y.markers)) {
      return false;
    }
  }
  return true;
}

}  // namespace cellbench::fuzz
