#pragma once

// Checked access to JSON-RPC params for the method handlers (internal).

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cellbench/daemon/rpc_error.hpp"

namespace cellbench::daemon {

/// Rejects unknown parameters at construction; each accessor throws RpcError(-32602) naming the
/// parameter and the problem.
class RpcParams {
 public:
  RpcParams(const nlohmann::json& params, std::initializer_list<std::string_view> allowed)
      : p_(params) {
    for (const auto& [key, value] : p_.items()) {
      bool ok = false;
      for (const auto a : allowed) ok = ok || key == a;
      if (!ok) throw invalid("unknown parameter '" + key + "'");
    }
  }

  std::optional<std::int64_t> integer(std::string_view key, std::int64_t lo, std::int64_t hi,
                                      bool required) const {
    const auto* v = find(key, required);
    if (v == nullptr) return std::nullopt;
    if (!v->is_number_integer() || v->get<std::int64_t>() < lo || v->get<std::int64_t>() > hi ||
        (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(hi))) {
      throw invalid("'" + std::string(key) + "' must be an integer in " + std::to_string(lo) +
                    ".." + std::to_string(hi) + ", got " + v->dump());
    }
    return v->get<std::int64_t>();
  }

  std::optional<std::string> string(std::string_view key, bool required,
                                    std::size_t max_len = 1000) const {
    const auto* v = find(key, required);
    if (v == nullptr) return std::nullopt;
    if (!v->is_string() || v->get_ref<const std::string&>().size() > max_len) {
      throw invalid("'" + std::string(key) + "' must be a string of at most " +
                    std::to_string(max_len) + " characters");
    }
    return v->get<std::string>();
  }

  /// A finite number in [lo, hi] (or (lo, hi] when lo_open).
  std::optional<double> number(std::string_view key, double lo, double hi, bool required,
                               bool lo_open = false) const {
    const auto* v = find(key, required);
    if (v == nullptr) return std::nullopt;
    const double d = v->is_number() ? v->get<double>() : 0.0;
    if (!v->is_number() || !(lo_open ? d > lo : d >= lo) || !(d <= hi)) {
      throw invalid("'" + std::string(key) + "' must be a number in " + (lo_open ? "(" : "[") +
                    trim(lo) + ", " + trim(hi) + "], got " + v->dump());
    }
    return d;
  }

  std::optional<bool> boolean(std::string_view key, bool required) const {
    const auto* v = find(key, required);
    if (v == nullptr) return std::nullopt;
    if (!v->is_boolean()) throw invalid("'" + std::string(key) + "' must be true or false");
    return v->get<bool>();
  }

  /// An array of exactly `n` finite numbers, each within [-limit, limit].
  std::optional<std::vector<double>> numbers(std::string_view key, std::size_t n, double limit,
                                             bool required) const {
    const auto* v = find(key, required);
    if (v == nullptr) return std::nullopt;
    const std::string what =
        "'" + std::string(key) + "' must be an array of " + std::to_string(n) + " numbers";
    if (!v->is_array() || v->size() != n) throw invalid(what + ", got " + v->dump());
    std::vector<double> out;
    for (const auto& e : *v) {
      if (!e.is_number() || !(std::abs(e.get<double>()) <= limit)) {
        throw invalid(what + " within +-" + trim(limit) + ", got " + v->dump());
      }
      out.push_back(e.get<double>());
    }
    return out;
  }

  std::optional<std::vector<std::string>> strings(std::string_view key, bool required) const {
    const auto* v = find(key, required);
    if (v == nullptr) return std::nullopt;
    if (!v->is_array()) throw invalid("'" + std::string(key) + "' must be an array of strings");
    std::vector<std::string> out;
    for (const auto& e : *v) {
      if (!e.is_string()) throw invalid("'" + std::string(key) + "' must be an array of strings");
      out.push_back(e.get<std::string>());
    }
    return out;
  }

  static std::string trim(double v) {
    std::string s = std::to_string(v);
    while (s.find('.') != std::string::npos && (s.back() == '0' || s.back() == '.')) {
      const bool dot = s.back() == '.';
      s.pop_back();
      if (dot) break;
    }
    return s;
  }

  static RpcError invalid(const std::string& why) {
    return RpcError(rpc_code::kInvalidParams, "Invalid params: " + why);
  }

 private:
  const nlohmann::json* find(std::string_view key, bool required) const {
    const auto it = p_.find(key);
    if (it == p_.end()) {
      if (required) throw invalid("missing parameter '" + std::string(key) + "'");
      return nullptr;
    }
    return &*it;
  }
  const nlohmann::json& p_;
};

}  // namespace cellbench::daemon
