#include "cellbench/sim_tracker/ndi_device.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "cellbench/tracker/crc16.hpp"
#include "cellbench/tracker/ndi_command.hpp"

namespace cellbench::sim_tracker {
namespace {

using tracker::crc16;
using tracker::format_ndi_reply;

Eigen::Isometry3d to_iso(const Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.q[0], p.q[1], p.q[2], p.q[3]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.p_mm[0], p.p_mm[1], p.p_mm[2]);
  return T;
}

std::string hex(unsigned v, int digits) {
  std::array<char, 16> b{};
  std::snprintf(b.data(), b.size(), "%0*X", digits, v);
  return b.data();
}

// Sign + `digits` digits of round(v * scale), clamped to the field.
void fixed(std::string& s, double v, int digits, double scale) {
  const double limit = std::pow(10.0, digits) - 1.0;
  double n = std::round(v * scale);
  n = std::fmax(-limit, std::fmin(limit, n));
  s += n < 0 ? '-' : '+';
  std::array<char, 24> b{};
  std::snprintf(b.data(), b.size(), "%0*lld", digits, static_cast<long long>(std::fabs(n)));
  s += b.data();
}

void put_u8(std::string& s, unsigned v) { s += static_cast<char>(v & 0xFFU); }
void put_u16(std::string& s, unsigned v) {
  put_u8(s, v);
  put_u8(s, v >> 8U);
}
void put_u32(std::string& s, std::uint32_t v) {
  put_u16(s, v & 0xFFFFU);
  put_u16(s, v >> 16U);
}
void put_f32(std::string& s, double v) {
  const auto f = static_cast<float>(v);
  std::uint32_t b = 0;
  std::memcpy(&b, &f, 4);
  put_u32(s, b);
}

bool parse_hex(std::string_view s, unsigned& v) {
  if (s.empty() || s.size() > 8) return false;
  v = 0;
  for (char c : s) {
    v <<= 4U;
    if (c >= '0' && c <= '9') {
      v |= static_cast<unsigned>(c - '0');
    } else if (c >= 'A' && c <= 'F') {
      v |= static_cast<unsigned>(c - 'A' + 10);
    } else if (c >= 'a' && c <= 'f') {
      v |= static_cast<unsigned>(c - 'a' + 10);
    } else {
      return false;
    }
  }
  return true;
}

constexpr std::uint8_t kInvalid = 0x01;
constexpr std::uint8_t kBadCrc = 0x04;
constexpr std::uint8_t kBadParamCount = 0x07;
constexpr std::uint8_t kBadHandle = 0x08;
constexpr std::uint8_t kBadPriority = 0x09;
constexpr std::uint8_t kBadMode = 0x0C;
constexpr std::uint8_t kNotInitialised = 0x10;
constexpr std::uint8_t kOutOfRange = 0x23;
constexpr std::uint8_t kNoHandles = 0x2D;

}  // namespace

NdiDevice::NdiDevice(SimTrackerConfig config, std::shared_ptr<const TruthSource> truth)
    : config_(std::move(config)), truth_(std::move(truth)), rng_(config_.seed) {
  power_up();
}

void NdiDevice::power_up() {
  mode_ = Mode::kReset;
  baud_ = 9600;
  ports_.clear();
  for (const auto& t : config_.tools) {
    if (!t.needs_rom) ports_[t.handle].tool = &t;
  }
}

std::string NdiDevice::on_break() {
  ++counters_.breaks;
  power_up();
  return format_ndi_reply("RESET");
}

std::uint32_t NdiDevice::frame_at(double t_s) const {
  const auto k = static_cast<std::int64_t>(std::floor(t_s * config_.frame_rate_hz));
  return static_cast<std::uint32_t>(static_cast<std::int64_t>(config_.frame_start) + frame_adjust_ +
                                    k);
}

void NdiDevice::inject(const SimFault& fault, double t_s) {
  switch (fault.kind) {
    case SimFault::Kind::kFlipCrc:
      flip_crc_ += fault.count;
      break;
    case SimFault::Kind::kTruncate:
      truncate_ += fault.count;
      break;
    case SimFault::Kind::kFrameWrap: {
      const std::uint32_t target = 0U - fault.frames_before_wrap;  // 2^32 - n
      frame_adjust_ +=
          static_cast<std::int64_t>(static_cast<std::uint32_t>(target - frame_at(t_s)));
      break;
    }
    case SimFault::Kind::kStall:
      break;
  }
}

std::string NdiDevice::error(std::uint8_t code) {
  ++counters_.errors_sent;
  return format_ndi_reply("ERROR" + hex(code, 2));
}

NdiDevice::Reply NdiDevice::command(std::string_view line, double t_s) {
  ++counters_.commands;
  const std::size_t sep = line.find_first_of(": ");
  std::string_view name = line.substr(0, sep);
  std::string_view params;
  if (sep != std::string_view::npos && line[sep] == ':') {
    // `NAME:params<CRC4>`: the CRC covers everything before it, the colon included.
    std::string_view rest = line.substr(sep + 1);
    if (rest.size() < 4) return {error(kBadCrc)};
    unsigned crc = 0;
    if (!parse_hex(line.substr(line.size() - 4), crc) ||
        crc16(line.substr(0, line.size() - 4)) != crc) {
      return {error(kBadCrc)};
    }
    params = rest.substr(0, rest.size() - 4);
  } else if (sep != std::string_view::npos) {
    params = line.substr(sep + 1);
  }
  return dispatch(name, params, t_s);
}

NdiDevice::Reply NdiDevice::dispatch(std::string_view name, std::string_view params, double t_s) {
  const auto okay = [] { return Reply{format_ndi_reply("OKAY")}; };
  const auto handle_param = [&](std::string_view p, Port*& port) -> std::uint8_t {
    unsigned h = 0;
    if (p.size() < 2 || !parse_hex(p.substr(0, 2), h)) return kBadParamCount;
    const auto it = ports_.find(static_cast<std::uint8_t>(h));
    if (it == ports_.end()) return kBadHandle;
    port = &it->second;
    return 0;
  };

  if (name == "INIT") {
    if (mode_ == Mode::kTracking) return {error(kBadMode)};
    mode_ = Mode::kSetup;
    return okay();
  }
  if (name == "COMM") {
    static constexpr std::pair<char, unsigned> kBauds[] = {
        {'0', 9600},   {'1', 14400},  {'2', 19200},   {'3', 38400}, {'4', 57600},
        {'5', 115200}, {'6', 921600}, {'7', 1228739}, {'A', 230400}};
    if (params.size() != 5) return {error(kBadParamCount)};
    unsigned baud = 0;
    for (const auto& [c, b] : kBauds) {
      if (c == params[0]) baud = b;
    }
    if (baud == 0 || params.substr(1) != "0000") return {error(kOutOfRange)};
    Reply r = okay();
    r.new_baud = baud;
    baud_ = baud;
    return r;
  }
  if (name == "VER") return {format_ndi_reply("Polaris Simulator (cellbench)\nFreeze Tag: sim\n")};
  if (name == "GETINFO") return {format_ndi_reply(std::string(params) + "=cellbench-sim")};
  if (name == "BEEP") return {format_ndi_reply("1")};
  if (name == "TSTOP") {
    if (mode_ == Mode::kReset) return {error(kNotInitialised)};
    if (mode_ != Mode::kTracking) return {error(kBadMode)};
    mode_ = Mode::kSetup;
    return okay();
  }
  if (name == "TX" || name == "BX") {
    if (mode_ != Mode::kTracking) return {error(kBadMode)};
    unsigned options = 0x0001;
    if (!params.empty() && (params.size() != 4 || !parse_hex(params, options))) {
      return {error(kBadParamCount)};
    }
    if ((options & 0x0001U) == 0 || (options & ~0x1805U) != 0) return {error(kOutOfRange)};
    Reply r{tracking_reply(name == "BX", static_cast<std::uint16_t>(options), t_s), true};
    ++counters_.tracking_replies;
    return r;
  }
  static constexpr std::string_view kKnown[] = {"PHRQ",   "PVWR",  "PHSR", "PHF",
                                                "PINIT",  "PENA",  "PDIS", "PHINF",
                                                "TSTART", "IRATE", "VSEL", "APIREV"};
  bool known = false;
  for (const auto k : kKnown) known = known || k == name;
  if (!known) return {error(kInvalid)};
  if (mode_ == Mode::kReset) return {error(kNotInitialised)};
  if (name == "APIREV") return {format_ndi_reply("G.001.005")};
  if (mode_ == Mode::kTracking) return {error(kBadMode)};  // set-up only outside tracking
  if (name == "IRATE" || name == "VSEL") return okay();
  if (name == "TSTART") {
    if (!params.empty() && params != "80") return {error(kOutOfRange)};
    if (params == "80")
      frame_adjust_ = -static_cast<std::int64_t>(config_.frame_start) -
                      static_cast<std::int64_t>(std::floor(t_s * config_.frame_rate_hz));
    mode_ = Mode::kTracking;
    return okay();
  }
  if (name == "PHRQ") {
    for (const auto& t : config_.tools) {
      if (t.needs_rom && ports_.find(t.handle) == ports_.end()) {
        ports_[t.handle].tool = &t;
        return {format_ndi_reply(hex(t.handle, 2))};
      }
    }
    return {error(kNoHandles)};
  }
  if (name == "PHSR") {
    unsigned which = 0;
    if (!params.empty() && (params.size() != 2 || !parse_hex(params, which))) {
      return {error(kBadParamCount)};
    }
    std::string s;
    int n = 0;
    for (const auto& [h, p] : ports_) {
      const bool usable = !p.tool->needs_rom || p.rom_loaded;
      // 01 (handles to free) is always empty: the simulator never times out a wireless tool.
      const bool match = which == 0 || (which == 2 && usable && !p.initialised) ||
                         (which == 3 && p.initialised && !p.enabled) || (which == 4 && p.enabled);
      if (!match) continue;
      const unsigned status = 0x001U | (p.initialised ? 0x010U : 0U) | (p.enabled ? 0x020U : 0U);
      s += hex(h, 2) + hex(status, 3);
      ++n;
    }
    return {format_ndi_reply(hex(static_cast<unsigned>(n), 2) + s)};
  }
  Port* port = nullptr;
  if (const std::uint8_t e = handle_param(params, port); e != 0) return {error(e)};
  if (name == "PVWR") {
    // hh + 4-hex address + 128 hex chars (64 bytes).
    unsigned addr = 0;
    if (params.size() != 2 + 4 + 128 || !parse_hex(params.substr(2, 4), addr)) {
      return {error(kBadParamCount)};
    }
    if (addr % 64 != 0 || addr >= 1024) return {error(kOutOfRange)};
    for (char c : params.substr(6)) {
      unsigned v = 0;
      if (!parse_hex(std::string_view(&c, 1), v)) return {error(kBadParamCount)};
    }
    if (addr == 0) port->rom_loaded = true;
    return okay();
  }
  if (name == "PHF") {
    unsigned h = 0;
    parse_hex(params.substr(0, 2), h);  // validated by handle_param
    ports_.erase(static_cast<std::uint8_t>(h));
    return okay();
  }
  if (name == "PINIT") {
    if (port->tool->needs_rom && !port->rom_loaded) return {error(0x13)};
    port->initialised = true;
    return okay();
  }
  if (name == "PHINF") return {format_ndi_reply("0100000000000000000000000000000")};
  if (name == "PENA") {
    if (params.size() != 3) return {error(kBadParamCount)};
    if (params[2] != 'S' && params[2] != 'D' && params[2] != 'B') return {error(kBadPriority)};
    if (!port->initialised) return {error(0x0E)};
    port->enabled = true;
    port->priority = params[2];
    return okay();
  }
  if (name == "PDIS") {
    port->enabled = false;
    return okay();
  }
  return {error(kInvalid)};
}

std::string NdiDevice::tracking_reply(bool binary, std::uint16_t options, double t_s) {
  const auto k = std::floor(t_s * config_.frame_rate_hz);
  const double t_frame = k / config_.frame_rate_hz;
  const std::uint32_t frame = frame_at(t_s);
  const bool all = (options & 0x0800U) != 0;
  std::normal_distribution<double> noise(0.0, config_.noise_mm);
  const Eigen::Isometry3d T_tracker_robot = to_iso(config_.T_tracker_robot);

  struct Record {
    std::uint8_t handle;
    bool valid;
    Eigen::Quaterniond q;
    Eigen::Vector3d p;
    std::uint32_t port_status;
  };
  std::vector<Record> records;
  for (const auto& [h, port] : ports_) {
    if (!port.enabled) continue;
    const SimTool& tool = *port.tool;
    // A robot tool whose truth is unavailable at the frame time is reported MISSING.
    const std::optional<Pose> T_robot_tcp =
        tool.on_robot ? truth_->observe(t_frame) : std::optional<Pose>{};
    const Eigen::Isometry3d T =
        tool.on_robot
            ? (T_robot_tcp ? T_tracker_robot * to_iso(*T_robot_tcp) * to_iso(tool.T_tcp_target)
                           : Eigen::Isometry3d::Identity())
            : to_iso(tool.T_tracker_target);
    Record r{h, !tool.on_robot || T_robot_tcp.has_value(), Eigen::Quaterniond(T.linear()),
             T.translation(), 0x31U};
    if (tool.occlusion_period_s > 0.0) {
      const double ph = std::fmod(t_frame - tool.occlusion_phase_s + 1e9 * tool.occlusion_period_s,
                                  tool.occlusion_period_s);
      if (ph < tool.occlusion_duration_s) r.valid = false;
    }
    const std::array<double, 3> p{r.p.x(), r.p.y(), r.p.z()};
    const bool has_truth = !tool.on_robot || T_robot_tcp.has_value();
    if (has_truth && !config_.volume.contains(p)) {
      r.port_status |= 0x40U;
      if (!all) r.valid = false;
    }
    if (r.valid && config_.noise_mm > 0.0) {
      r.p += Eigen::Vector3d(noise(rng_), noise(rng_), noise(rng_));
    }
    if (r.q.w() < 0) r.q.coeffs() = -r.q.coeffs();
    records.push_back(r);
  }
  // Strays: all of them are counted; positions of out-of-volume ones only with 0x0800.
  std::vector<std::pair<Eigen::Vector3d, bool>> strays;
  if ((options & 0x1000U) != 0) {
    for (const auto& s : config_.strays_mm) {
      Eigen::Vector3d p(s[0], s[1], s[2]);
      const bool oov = !config_.volume.contains(s);
      if (config_.noise_mm > 0.0) p += Eigen::Vector3d(noise(rng_), noise(rng_), noise(rng_));
      strays.emplace_back(p, oov);
    }
  }

  std::string out;
  if (!binary) {
    std::string s = hex(static_cast<unsigned>(records.size()), 2);
    for (const auto& r : records) {
      s += hex(r.handle, 2);
      if (r.valid) {
        for (double c : {r.q.w(), r.q.x(), r.q.y(), r.q.z()}) fixed(s, c, 5, 10000.0);
        for (int i = 0; i < 3; ++i) fixed(s, r.p[i], 6, 100.0);
        fixed(s, config_.rms_mm, 5, 10000.0);
      } else {
        s += "MISSING";
      }
      s += hex(r.port_status, 8) + hex(frame, 8);
      if ((options & 0x0004U) != 0) s += "MISSING";
      s += '\n';
    }
    if ((options & 0x1000U) != 0) {
      s += hex(static_cast<unsigned>(strays.size()), 2);
      const std::size_t chars = (strays.size() + 3) / 4;
      const std::size_t pad = chars * 4 - strays.size();
      for (std::size_t c = 0; c < chars; ++c) {
        unsigned nibble = 0;
        for (std::size_t b = 0; b < 4; ++b) {
          const std::size_t bit = c * 4 + b;
          nibble <<= 1U;
          if (bit >= pad && strays[bit - pad].second) nibble |= 1U;
        }
        s += hex(nibble, 1);
      }
      for (const auto& [p, oov] : strays) {
        if (oov && !all) continue;
        for (int i = 0; i < 3; ++i) fixed(s, p[i], 6, 100.0);
      }
    }
    s += "0000";
    out = format_ndi_reply(s);
    if (flip_crc_ > 0) {
      --flip_crc_;
      ++counters_.crc_flipped;
      char& c = out[out.size() - 2];
      c = c == '0' ? '1' : '0';
    }
  } else {
    std::string body;
    put_u8(body, static_cast<unsigned>(records.size()));
    for (const auto& r : records) {
      put_u8(body, r.handle);
      put_u8(body, r.valid ? 0x01U : 0x02U);
      if (r.valid) {
        for (double c : {r.q.w(), r.q.x(), r.q.y(), r.q.z()}) put_f32(body, c);
        for (int i = 0; i < 3; ++i) put_f32(body, r.p[i]);
        put_f32(body, config_.rms_mm);
      }
      put_u32(body, r.port_status);
      put_u32(body, frame);
      if ((options & 0x0004U) != 0) put_u8(body, 0x02U);
    }
    if ((options & 0x1000U) != 0) {
      put_u8(body, static_cast<unsigned>(strays.size()));
      for (std::size_t b = 0; b < (strays.size() + 7) / 8; ++b) {
        unsigned byte = 0;
        for (std::size_t i = 0; i < 8 && b * 8 + i < strays.size(); ++i) {
          if (strays[b * 8 + i].second) byte |= 1U << i;
        }
        put_u8(body, byte);
      }
      for (const auto& [p, oov] : strays) {
        for (int i = 0; i < 3; ++i) put_f32(body, p[i]);
      }
    }
    put_u16(body, 0x0000);
    std::string header("\xC4\xA5", 2);
    put_u16(header, static_cast<unsigned>(body.size()));
    put_u16(header, crc16(header));
    std::uint16_t body_crc = crc16(body);
    if (flip_crc_ > 0) {
      --flip_crc_;
      ++counters_.crc_flipped;
      body_crc ^= 0x0100U;
    }
    out = header + body;
    put_u16(out, body_crc);
  }
  if (truncate_ > 0) {
    --truncate_;
    ++counters_.truncated;
    out.resize(out.size() / 2);
  }
  return out;
}

}  // namespace cellbench::sim_tracker
