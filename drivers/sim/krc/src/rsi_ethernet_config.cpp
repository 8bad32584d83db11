#include "cellbench/sim_krc/rsi_ethernet_config.hpp"

#include <charconv>
#include <fstream>
#include <pugixml.hpp>
#include <sstream>
#include <stdexcept>

namespace cellbench::sim_krc {
namespace {

std::string trimmed(const char* s) {
  std::string t = s;
  const auto b = t.find_first_not_of(" \t\r\n");
  const auto e = t.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
}

std::vector<RsiConfigElement> elements(const pugi::xml_node& section, const std::string& origin,
                                       const char* what) {
  std::vector<RsiConfigElement> out;
  for (const pugi::xml_node e : section.child("ELEMENTS").children("ELEMENT")) {
    RsiConfigElement el;
    el.tag = e.attribute("TAG").value();
    el.type = e.attribute("TYPE").value();
    el.indx = e.attribute("INDX").value();
    el.holdon = std::string(e.attribute("HOLDON").value()) == "1";
    if (el.tag.empty()) throw std::runtime_error(origin + ": " + what + " ELEMENT without TAG");
    out.push_back(std::move(el));
  }
  return out;
}

}  // namespace

RsiEthernetConfig RsiEthernetConfig::parse(const std::string& xml, const std::string& origin) {
  pugi::xml_document doc;
  const auto res = doc.load_string(xml.c_str());
  if (!res) {
    throw std::runtime_error(origin + ": not well-formed XML at offset " +
                             std::to_string(res.offset) + ": " + res.description());
  }
  const pugi::xml_node root = doc.child("ROOT");
  const pugi::xml_node cfg = root.child("CONFIG");
  if (!root || !cfg) throw std::runtime_error(origin + ": missing ROOT/CONFIG");
  RsiEthernetConfig c;
  c.ip_number = trimmed(cfg.child_value("IP_NUMBER"));
  const std::string port = trimmed(cfg.child_value("PORT"));
  unsigned v = 0;
  const auto [p, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
  if (ec != std::errc() || p != port.data() + port.size() || v > 65535) {
    throw std::runtime_error(origin + ": CONFIG/PORT is not a port number: '" + port + "'");
  }
  c.port = static_cast<std::uint16_t>(v);
  c.sentype = trimmed(cfg.child_value("SENTYPE"));
  if (c.sentype.empty()) throw std::runtime_error(origin + ": CONFIG/SENTYPE is empty");
  c.only_send = trimmed(cfg.child_value("ONLYSEND")) == "TRUE";
  c.send = elements(root.child("SEND"), origin, "SEND");
  c.receive = elements(root.child("RECEIVE"), origin, "RECEIVE");
  return c;
}

RsiEthernetConfig RsiEthernetConfig::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

RsiEthernetConfig RsiEthernetConfig::cellbench_default() {
  RsiEthernetConfig c;
  for (const char* t : {"DEF_RIst", "DEF_RSol", "DEF_AIPos", "DEF_ASPos"}) {
    c.send.push_back({t, "DOUBLE", "INTERNAL", false});
  }
  c.send.push_back({"DEF_Delay", "LONG", "INTERNAL", false});
  int ch = 1;
  for (const char* t : {"RKorr.X", "RKorr.Y", "RKorr.Z", "RKorr.A", "RKorr.B", "RKorr.C"}) {
    c.receive.push_back({t, "DOUBLE", std::to_string(ch++), true});
  }
  return c;
}

}  // namespace cellbench::sim_krc
