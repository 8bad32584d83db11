#include "cellbench/kuka/eki_messages.hpp"

#include <charconv>
#include <pugixml.hpp>
#include <sstream>

namespace cellbench::kuka {
namespace {

std::string num(double v, int decimals = 4) {
  // Fixed notation (KRL reads no exponents): up to 309 integer digits for DBL_MAX, so 64 bytes were
  // too few for |v| >= 1e59 and the attribute came out empty (found by tests/fuzz/fuzz_eki_stream).
  char buf[400];
  if (v == 0.0) v = 0.0;
  const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  return std::string(buf, ec == std::errc() ? static_cast<std::size_t>(p - buf) : 0);
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

bool parse_double(const char* s, double& out) {
  const std::string_view t(s);
  if (t.empty()) return false;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
  return ec == std::errc() && p == t.data() + t.size();
}

}  // namespace

const char* to_string(EkiEvent e) {
  switch (e) {
    case EkiEvent::kAccepted:
      return "accepted";
    case EkiEvent::kStarted:
      return "started";
    case EkiEvent::kReached:
      return "reached";
    case EkiEvent::kError:
      return "error";
  }
  return "error";
}

std::string write_move(std::uint32_t id, const MoveCommand& c) {
  std::string s =
      "<CbMove Id=\"" + std::to_string(id) + "\" Type=\"" +
      std::to_string(c.type == MotionType::kLin ? EkiProtocol::kTypeLin : EkiProtocol::kTypePtp) +
      "\"";
  s += " X=\"" + num(c.target.x_mm) + "\" Y=\"" + num(c.target.y_mm) + "\" Z=\"" +
       num(c.target.z_mm) + "\"";
  s += " A=\"" + num(c.target.a_deg) + "\" B=\"" + num(c.target.b_deg) + "\" C=\"" +
       num(c.target.c_deg) + "\"";
  s += " Vel=\"" + num(c.velocity) + "\" Acc=\"" + num(c.acceleration) + "\" Blend=\"" +
       num(c.blend_mm) + "\"";
  s += " Tool=\"" + std::to_string(c.tool) + "\" Base=\"" + std::to_string(c.base) + "\"/>";
  return s;
}

std::string write_stop(std::uint32_t id) { return "<CbStop Id=\"" + std::to_string(id) + "\"/>"; }

std::string write_state(const EkiStateMessage& m) {
  std::string s = "<CbState Id=\"" + std::to_string(m.id) + "\" Event=\"" + to_string(m.event) +
                  "\" Text=\"" + xml_escape(m.text) + "\"";
  s += " X=\"" + num(m.pose.x_mm) + "\" Y=\"" + num(m.pose.y_mm) + "\" Z=\"" + num(m.pose.z_mm) +
       "\" A=\"" + num(m.pose.a_deg) + "\" B=\"" + num(m.pose.b_deg) + "\" C=\"" +
       num(m.pose.c_deg) + "\"";
  for (std::size_t i = 0; i < 6; ++i) {
    s += " A" + std::to_string(i + 1) + "=\"" + num(m.axes[i]) + "\"";
  }
  return s + "/>";
}

std::optional<EkiStateMessage> parse_state(const std::string& record, std::string* error) {
  const auto fail = [&](const std::string& why) -> std::optional<EkiStateMessage> {
    if (error) *error = why;
    return std::nullopt;
  };
  pugi::xml_document doc;
  const auto res = doc.load_buffer(record.data(), record.size());
  if (!res) return fail(std::string("not well-formed XML: ") + res.description());
  const pugi::xml_node n = doc.child(EkiProtocol::kStateRecord);
  if (!n) return fail("not a CbState record");
  EkiStateMessage m;
  const std::string id = n.attribute("Id").value();
  const auto [p, ec] = std::from_chars(id.data(), id.data() + id.size(), m.id);
  if (id.empty() || ec != std::errc() || p != id.data() + id.size()) {
    return fail("CbState without a numeric Id");
  }
  const std::string ev = n.attribute("Event").value();
  if (ev == "accepted") {
    m.event = EkiEvent::kAccepted;
  } else if (ev == "started") {
    m.event = EkiEvent::kStarted;
  } else if (ev == "reached") {
    m.event = EkiEvent::kReached;
  } else if (ev == "error") {
    m.event = EkiEvent::kError;
  } else {
    return fail("CbState with unknown Event '" + ev + "'");
  }
  m.text = n.attribute("Text").value();
  double* pose[6] = {&m.pose.x_mm,  &m.pose.y_mm,  &m.pose.z_mm,
                     &m.pose.a_deg, &m.pose.b_deg, &m.pose.c_deg};
  const char* names[6] = {"X", "Y", "Z", "A", "B", "C"};
  for (int i = 0; i < 6; ++i) {
    const auto a = n.attribute(names[i]);
    if (a && !parse_double(a.value(), *pose[i])) return fail(std::string("bad ") + names[i]);
  }
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string nm = "A" + std::to_string(i + 1);
    const auto a = n.attribute(nm.c_str());
    if (a && !parse_double(a.value(), m.axes[i])) return fail("bad " + nm);
  }
  return m;
}

}  // namespace cellbench::kuka
