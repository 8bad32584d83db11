#include "cellbench/tracker/line_stream_parser.hpp"

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

namespace cellbench::tracker {
namespace {

using Result = LineStreamParser::Result;

bool parse_handle(std::string_view s, std::uint8_t& h) {
  unsigned v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, 16);
  if (ec != std::errc() || p != s.data() + s.size() || s.empty() || s.size() > 2) return false;
  h = static_cast<std::uint8_t>(v);
  return true;
}

bool parse_status(std::string_view s, ToolStatus& st) {
  if (s == "ok") {
    st = ToolStatus::kValid;
  } else if (s == "missing") {
    st = ToolStatus::kMissing;
  } else if (s == "disabled") {
    st = ToolStatus::kDisabled;
  } else {
    return false;
  }
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

bool finite_number(std::string_view s, double& v) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && !s.empty() && std::isfinite(v);
}

// CSV by hand: the rows are 11 plain numeric fields, no quoting; from_chars is locale-free.
Result parse_csv(std::string_view line, LineSample& out, std::string& error) {
  std::vector<std::string_view> f;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    f.push_back(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (f.size() != 11) {
    error = "expected 11 CSV fields, got " + std::to_string(f.size());
    return Result::kError;
  }
  double frame = 0.0;
  if (!finite_number(f[0], frame) || frame < 0 || frame > 4294967295.0 ||
      std::floor(frame) != frame) {
    error = "field 'frame': '" + std::string(f[0]) + "' is not a 32-bit unsigned integer";
    return Result::kError;
  }
  out.frame = static_cast<std::uint32_t>(frame);
  if (!parse_handle(f[1], out.tool.handle)) {
    error = "field 'handle': '" + std::string(f[1]) + "' is not 1-2 hex digits";
    return Result::kError;
  }
  if (!parse_status(f[2], out.tool.status)) {
    error = "field 'status': '" + std::string(f[2]) + "' is not ok, missing or disabled";
    return Result::kError;
  }
  static constexpr const char* kNames[] = {"qw",   "qx",   "qy",   "qz",
                                           "x_mm", "y_mm", "z_mm", "rms_mm"};
  double v[8] = {};
  for (int i = 0; i < 8; ++i) {
    const std::string_view s = f[static_cast<std::size_t>(3 + i)];
    if (out.tool.status != ToolStatus::kValid && s.empty()) continue;
    if (!finite_number(s, v[i])) {
      error =
          std::string("field '") + kNames[i] + "': '" + std::string(s) + "' is not a finite number";
      return Result::kError;
    }
  }
  out.tool.q_tracker_tool = {v[0], v[1], v[2], v[3]};
  out.tool.p_tracker_tool_mm = {v[4], v[5], v[6]};
  out.tool.rms_mm = v[7];
  return Result::kSample;
}

Result parse_json(std::string_view line, LineSample& out, std::string& error) {
  const nlohmann::json j = nlohmann::json::parse(line.begin(), line.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    error = "not a JSON object";
    return Result::kError;
  }
  const auto field = [&](const char* name) -> const nlohmann::json* {
    const auto it = j.find(name);
    return it == j.end() ? nullptr : &*it;
  };
  const auto* handle = field("handle");
  if (handle == nullptr || !handle->is_string() ||
      !parse_handle(handle->get_ref<const std::string&>(), out.tool.handle)) {
    error = "field 'handle': missing or not a hex string";
    return Result::kError;
  }
  const auto* frame = field("frame");
  if (frame == nullptr || !frame->is_number_unsigned() ||
      frame->get<std::uint64_t>() > 0xFFFFFFFFULL) {
    error = "field 'frame': missing or not a 32-bit unsigned integer";
    return Result::kError;
  }
  out.frame = static_cast<std::uint32_t>(frame->get<std::uint64_t>());
  const auto* status = field("status");
  if (status == nullptr || !status->is_string() ||
      !parse_status(status->get_ref<const std::string&>(), out.tool.status)) {
    error = "field 'status': missing or not ok, missing or disabled";
    return Result::kError;
  }
  out.tool.q_tracker_tool = {1.0, 0.0, 0.0, 0.0};
  out.tool.p_tracker_tool_mm = {0.0, 0.0, 0.0};
  out.tool.rms_mm = 0.0;
  if (out.tool.status != ToolStatus::kValid) return Result::kSample;
  const auto numbers = [&](const char* name, double* dst, std::size_t n) {
    const auto* a = field(name);
    if (a == nullptr || !a->is_array() || a->size() != n) return false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!(*a)[i].is_number()) return false;
      dst[i] = (*a)[i].get<double>();
      if (!std::isfinite(dst[i])) return false;
    }
    return true;
  };
  if (!numbers("q", out.tool.q_tracker_tool.data(), 4)) {
    error = "field 'q': expected 4 finite numbers [w,x,y,z]";
    return Result::kError;
  }
  if (!numbers("p_mm", out.tool.p_tracker_tool_mm.data(), 3)) {
    error = "field 'p_mm': expected 3 finite numbers";
    return Result::kError;
  }
  if (const auto* rms = field("rms_mm"); rms != nullptr) {
    if (!rms->is_number() || !std::isfinite(rms->get<double>())) {
      error = "field 'rms_mm': not a finite number";
      return Result::kError;
    }
    out.tool.rms_mm = rms->get<double>();
  }
  return Result::kSample;
}

}  // namespace

Result LineStreamParser::parse(std::string_view line, LineSample& out, std::string& error) const {
  line = trim(line);
  if (line.empty() || line.front() == '#') return Result::kSkip;
  out.tool.has_frame = true;
  out.tool.port_status = 0;
  if (line.front() == '{') {
    const Result r = parse_json(line, out, error);
    out.tool.frame = out.frame;
    return r;
  }
  if (line.substr(0, 5) == "frame") return Result::kSkip;  // CSV header
  const Result r = parse_csv(line, out, error);
  out.tool.frame = out.frame;
  return r;
}

}  // namespace cellbench::tracker
