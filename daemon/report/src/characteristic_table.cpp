#include "cellbench/report/characteristic_table.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace cellbench::report {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double num(const json& o, const char* key) {
  return o.is_object() && o.contains(key) && o[key].is_number() ? o[key].get<double>() : kNaN;
}

std::size_t count(const json& o, const char* key) {
  return o.is_object() && o.contains(key) && o[key].is_number_integer()
             ? static_cast<std::size_t>(std::max<std::int64_t>(0, o[key].get<std::int64_t>()))
             : 0;
}

std::string text(const json& o, const char* key) {
  if (!o.is_object() || !o.contains(key)) return {};
  return o[key].is_string() ? o[key].get<std::string>() : o[key].dump();
}

std::string shortest(double v) {
  if (!std::isfinite(v)) return {};
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

class Builder {
 public:
  explicit Builder(const MeasurementUncertainty& u) : u_(u) {}

  void add(const std::string& group, const std::string& name, double value, const std::string& unit,
           double standard_u, const std::string& clause, std::size_t n) {
    if (!std::isfinite(value)) return;
    rows.push_back(
        {group, name, value, unit, MeasurementUncertainty::kCoverage * standard_u, clause, n});
  }

  void pose(const json& c) {
    const double pp = u_.pose_point_mm();
    for (const auto& p : c.value("poses", json::array())) {
      std::string g = text(p, "pose");
      if (p.contains("direction")) g += " dir " + text(p, "direction");
      const std::size_t n = count(p, "n");
      for (const char* k : {"AP_p", "AP_x", "AP_y", "AP_z"}) {
        add(g, k, num(p, k), "mm", u_.absolute_mm(pp, n), "7.2.1", n);
      }
      add(g, "RP_l", num(p, "RP_l"), "mm", MeasurementUncertainty::repeatability_mm(pp), "7.2.2",
          n);
      for (const char* k : {"AP_a", "AP_b", "AP_c"}) {
        add(g, k, num(p, k), "deg", u_.orientation_deg(), "7.2.1", n);
      }
      for (const char* k : {"RP_a", "RP_b", "RP_c"}) {
        add(g, k, num(p, k), "deg", u_.orientation_deg(), "7.2.2", n);
      }
    }
    for (const auto& v : c.value("vAP", json::array())) {
      add(text(v, "pose"), "vAP_p", num(v, "vAP_p"), "mm", u_.distance_mm(pp, count(v, "n")),
          "7.2.3", count(v, "n"));
    }
    for (const auto& d : c.value("distance", json::array())) {
      const std::string g = text(d, "from") + "-" + text(d, "to");
      const std::size_t n = count(d, "n");
      for (const char* k : {"AD_p", "AD_x", "AD_y", "AD_z"}) {
        add(g, k, num(d, k), "mm", u_.distance_mm(pp, n), "7.3.2", n);
      }
      for (const char* k : {"RD_p", "RD_x", "RD_y", "RD_z"}) {
        add(g, k, num(d, k), "mm", MeasurementUncertainty::distance_repeatability_mm(pp), "7.3.3",
            n);
      }
    }
    for (const auto& d : c.value("drift", json::array())) {
      const std::string g = "drift " + text(d, "pose");
      const std::size_t n = count(d, "n");
      add(g, "dAP_p", num(d, "dAP_p"), "mm", u_.distance_mm(pp, n), "7.6", n);
      add(g, "dRP_l", num(d, "dRP_l"), "mm",
          std::sqrt(2.0) * MeasurementUncertainty::repeatability_mm(pp), "7.6", n);
    }
    for (const auto& s : c.value("stabilisation", json::array())) {
      if (!s.contains("stabilisation_time_s")) continue;
      const std::string g = text(s, "pose") + " cycle " + text(s, "cycle");
      add(g, "t", num(s, "stabilisation_time_s"), "s", kNaN, "7.4", 1);
      add(g, "OV", num(s, "overshoot_mm"), "mm", u_.path_point_mm(), "7.5", 1);
    }
    add("stabilisation", "t (mean)", num(c, "stabilisation_time_s"), "s", kNaN, "7.4", 0);
    add("stabilisation", "OV (max)", num(c, "overshoot_mm"), "mm", u_.path_point_mm(), "7.5", 0);
    for (const auto& s : c.value("posing_time", json::array())) {
      add(text(s, "step") + " cycle " + text(s, "cycle"), "posing time", num(s, "posing_time_s"),
          "s", kNaN, "9", 1);
    }
    add("posing time", "mean", num(c, "mean_posing_time_s"), "s", kNaN, "9", 0);
  }

  void path(const json& c) {
    const double fp = u_.path_point_mm();
    std::size_t n = 0;
    if (c.contains("command") && c["command"].is_object()) n = count(c["command"], "cycles");
    add("path", "AT_p", num(c, "AT_p"), "mm", u_.absolute_mm(fp, n), "8.2", n);
    add("path", "RT_p", num(c, "RT_p"), "mm", MeasurementUncertainty::repeatability_mm(fp), "8.3",
        n);
    for (const char* k : {"AT_a", "AT_b", "AT_c"}) {
      add("path", k, num(c, k), "deg", u_.orientation_deg(), "8.2", n);
    }
    for (const char* k : {"RT_a", "RT_b", "RT_c"}) {
      add("path", k, num(c, k), "deg", u_.orientation_deg(), "8.3", n);
    }
    const double vc = c.contains("command") ? num(c["command"], "velocity_mm_s") : kNaN;
    const double us = u_.speed_mm_s();
    const double planes = std::max(1.0, num(c, "velocity_planes"));
    const double nn = static_cast<double>(std::max<std::size_t>(1, n));
    add("path", "AV", num(c, "AV_pct"), "%", 100.0 * us / std::sqrt(planes * nn) / vc, "8.6", n);
    add("path", "RV", num(c, "RV_pct"), "%", 300.0 * us / vc, "8.6", n);
    add("path", "FV", num(c, "FV_mm_s"), "mm/s", std::sqrt(2.0) * us, "8.6", n);
    add("path", "v_mean", num(c, "v_mean_mm_s"), "mm/s", us / std::sqrt(planes * nn), "8.6", n);
    for (const auto& k : c.value("corners", json::array())) {
      const std::string g = "corner " + text(k, "corner");
      add(g, "CR", num(k, "CR_mm"), "mm", u_.absolute_mm(fp, n), "8.5", n);
      add(g, "CO", num(k, "CO_mm"), "mm", fp, "8.5", n);
    }
    if (c.contains("corners")) {
      add("corners (max)", "CR", num(c, "CR_mm"), "mm", u_.absolute_mm(fp, n), "8.5", n);
      add("corners (max)", "CO", num(c, "CO_mm"), "mm", fp, "8.5", n);
    }
    if (c.contains("weaving") && c["weaving"].is_object()) {
      const json& w = c["weaving"];
      add("weaving", "WS", num(w, "WS_pct"), "%", kNaN, "11", n);
      add("weaving", "WF", num(w, "WF_pct"), "%", kNaN, "11", n);
    }
  }

  std::vector<CharacteristicRow> rows;

 private:
  const MeasurementUncertainty& u_;
};

}  // namespace

bool CharacteristicRow::within_iso_fraction() const {
  return std::isfinite(uncertainty) && std::isfinite(value) &&
         uncertainty <= MeasurementUncertainty::kIsoFraction * std::fabs(value);
}

std::vector<CharacteristicRow> characteristic_rows(const json& characteristics,
                                                   const MeasurementUncertainty& u) {
  Builder b(u);
  if (!characteristics.is_object()) return {};
  if (characteristics.contains("poses") || characteristics.contains("stabilisation") ||
      characteristics.contains("posing_time")) {
    b.pose(characteristics);
  }
  if (characteristics.contains("AT_p") || characteristics.contains("weaving") ||
      characteristics.contains("corners")) {
    b.path(characteristics);
  }
  return std::move(b.rows);
}

std::string characteristics_csv(const std::vector<CharacteristicRow>& rows) {
  std::string s = "group,name,value,unit,U_k2,clause,n,within_25pct\n";
  for (const auto& r : rows) {
    s += csv_field(r.group) + "," + csv_field(r.name) + "," + shortest(r.value) + "," + r.unit +
         "," + shortest(r.uncertainty) + "," + r.clause + "," +
         (r.n > 0 ? std::to_string(r.n) : std::string()) + "," +
         (std::isfinite(r.uncertainty) ? (r.within_iso_fraction() ? "yes" : "no") : "") + "\n";
  }
  return s;
}

json characteristics_json(const std::vector<CharacteristicRow>& rows) {
  json a = json::array();
  const auto opt = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  for (const auto& r : rows) {
    a.push_back({{"group", r.group},
                 {"name", r.name},
                 {"value", opt(r.value)},
                 {"unit", r.unit},
                 {"U_k2", opt(r.uncertainty)},
                 {"clause", r.clause},
                 {"n", r.n > 0 ? json(r.n) : json(nullptr)},
                 {"within_25pct",
                  std::isfinite(r.uncertainty) ? json(r.within_iso_fraction()) : json(nullptr)}});
  }
  return a;
}

}  // namespace cellbench::report
