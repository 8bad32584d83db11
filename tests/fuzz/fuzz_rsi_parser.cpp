// RsiParser on arbitrary bytes (one datagram per input).
// Invariants: never throws; a state that parsed ok has an IPOC; extras are counted within bounds
// and NUL-terminated; an accepted datagram written back as a canonical <Rob> parses to the same
// state (typed values, presence bits, IPOC, Delay, every extra in order).
#include <array>
#include <charconv>
#include <cstring>
#include <string>

#include "cellbench/kuka/rsi_parser.hpp"
#include "fuzz_support.hpp"

namespace {

using cellbench::kuka::RsiExtra;
using cellbench::kuka::RsiParser;
using cellbench::kuka::RsiParseStatus;
using cellbench::kuka::RsiState;

void put_double(std::string& out, double v) {
  std::array<char, 64> b{};
  const auto [p, ec] = std::to_chars(b.data(), b.data() + b.size(), v);  // shortest round trip
  FUZZ_CHECK(ec == std::errc());
  out.append(b.data(), p);
}

void put_attr(std::string& out, std::string_view name, std::string_view value) {
  const char q = value.find('"') == std::string_view::npos ? '"' : '\'';
  out += ' ';
  out += name;
  out += '=';
  out += q;
  out += value;
  out += q;
}

std::string write_rob(const RsiState& s) {
  static constexpr const char* kCart[6] = {"X", "Y", "Z", "A", "B", "C"};
  static constexpr const char* kAxes[6] = {"A1", "A2", "A3", "A4", "A5", "A6"};
  static constexpr const char* kExt[6] = {"E1", "E2", "E3", "E4", "E5", "E6"};
  struct Typed {
    const char* name;
    RsiState::Field field;
    const std::array<double, 6>* values;
    const char* const* attrs;
  };
  const Typed typed[] = {
      {"RIst", RsiState::kRIst, &s.r_ist, kCart},
      {"RSol", RsiState::kRSol, &s.r_sol, kCart},
      {"AIPos", RsiState::kAIPos, &s.ai_pos_deg, kAxes},
      {"ASPos", RsiState::kASPos, &s.as_pos_deg, kAxes},
      {"EIPos", RsiState::kEIPos, &s.ei_pos, kExt},
      {"ESPos", RsiState::kESPos, &s.es_pos, kExt},
      {"MACur", RsiState::kMACur, &s.ma_cur, kAxes},
  };
  std::string out = s.root_type_kuka ? "<Rob Type=\"KUKA\">" : "<Rob Type=\"other\">";
  for (const Typed& t : typed) {
    if (!s.has(t.field)) continue;
    out += '<';
    out += t.name;
    for (std::size_t i = 0; i < 6; ++i) {
      std::string v;
      put_double(v, (*t.values)[i]);
      put_attr(out, t.attrs[i], v);
    }
    out += "/>";
  }
  if (s.has(RsiState::kDelay)) out += "<Delay D=\"" + std::to_string(s.delay) + "\"/>";
  for (std::size_t i = 0; i < s.extra_count; ++i) {
    const RsiExtra& e = s.extras[i];
    out += '<';
    out += e.element_name();
    if (e.attribute_name().empty()) {
      out += '>';
      out += e.value_text();
      out += "</";
      out += e.element_name();
      out += '>';
    } else {
      put_attr(out, e.attribute_name(), e.value_text());
      out += "/>";
    }
  }
  out += "<IPOC>" + std::to_string(s.ipoc) + "</IPOC></Rob>";
  return out;
}

template <std::size_t N>
bool terminated(const std::array<char, N>& a) {
  return std::memchr(a.data(), '\0', N) != nullptr;
}

void check_same(const RsiState& a, const RsiState& b) {
  FUZZ_CHECK(a.ipoc == b.ipoc);
  FUZZ_CHECK(a.present == b.present);
  FUZZ_CHECK(a.delay == b.delay);
  FUZZ_CHECK(a.root_type_kuka == b.root_type_kuka);
  const std::array<double, 6> RsiState::*arrays[] = {
      &RsiState::r_ist,  &RsiState::r_sol,  &RsiState::ai_pos_deg, &RsiState::as_pos_deg,
      &RsiState::ei_pos, &RsiState::es_pos, &RsiState::ma_cur};
  for (const auto m : arrays) {
    for (std::size_t i = 0; i < 6; ++i) FUZZ_CHECK(cellbench::fuzz::same((a.*m)[i], (b.*m)[i]));
  }
  FUZZ_CHECK(a.extra_count == b.extra_count);
  FUZZ_CHECK(a.extras_overflow == b.extras_overflow);
  for (std::size_t i = 0; i < a.extra_count; ++i) {
    FUZZ_CHECK(a.extras[i].element_name() == b.extras[i].element_name());
    FUZZ_CHECK(a.extras[i].attribute_name() == b.extras[i].attribute_name());
    FUZZ_CHECK(a.extras[i].value_text() == b.extras[i].value_text());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view datagram(reinterpret_cast<const char*>(data), size);
  RsiState s;
  s.t_host_ns = 42;
  const RsiParseStatus st = RsiParser::parse(datagram, s);
  FUZZ_CHECK(!to_string(st).empty());
  FUZZ_CHECK(s.t_host_ns == 42);  // the caller's receive time survives
  FUZZ_CHECK(s.extra_count <= RsiState::kMaxExtras);
  for (std::size_t i = 0; i < s.extra_count; ++i) {
    FUZZ_CHECK(terminated(s.extras[i].element) && terminated(s.extras[i].attribute) &&
               terminated(s.extras[i].text));
    FUZZ_CHECK(!s.extras[i].element_name().empty());
  }
  if (st != RsiParseStatus::kOk) return 0;
  FUZZ_CHECK(s.has(RsiState::kIpoc));
  for (std::size_t i = 0; i < s.extra_count; ++i) {
    if (s.extras[i].truncated) return 0;  // the canonical form cannot restore cut values
  }
  if (s.extras_overflow) return 0;

  const std::string canonical = write_rob(s);
  RsiState again;
  again.t_host_ns = 42;
  const RsiParseStatus st2 = RsiParser::parse(canonical, again);
  if (st2 != RsiParseStatus::kOk) {
    std::fprintf(stderr, "canonical form rejected (%s): %s\n", std::string(to_string(st2)).c_str(),
                 canonical.c_str());
  }
  FUZZ_CHECK(st2 == RsiParseStatus::kOk);
  check_same(s, again);
  return 0;
}
