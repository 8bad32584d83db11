// The hand-written RSI parser on literal datagrams, cross-checked against pugixml.
#include "cellbench/kuka/rsi_parser.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <pugixml.hpp>
#include <random>
#include <string>
#include <vector>

namespace {

using cellbench::kuka::RsiParser;
using cellbench::kuka::RsiParseStatus;
using cellbench::kuka::RsiState;

// Real KRC4 / RSI 3 capture (erensezener/kuka-rsi3-communicator), with the double space before C17.
const std::string kRealCapture =
    "<Rob Type=\"KUKA\"><AIPos A1=\"0.0\" A2=\"-90.0\" A3=\"90.0\" A4=\"0.0\" A5=\"0.0\" "
    "A6=\"0.0\"/><ASPos A1=\"0.0\" A2=\"-90.0\" A3=\"90.0\" A4=\"0.0\" A5=\"0.0\" A6=\"0.0\"/>"
    "<Delay D=\"0\"/><Tech C11=\"0.0\" C12=\"0.0\" C13=\"0.0\" C14=\"0.0\" C15=\"0.0\" C16=\"0.0\" "
    " "
    "C17=\"0.0\" C18=\"0.0\" C19=\"0.0\" C110=\"0.0\"/><DiL>0</DiL><Digout o1=\"0\" o2=\"0\" "
    "o3=\"0\"/><Source1>-19.8</Source1><IPOC>762192</IPOC></Rob>\n";

// Second public example: Cartesian RIst/RSol, A = +-180 flips between actual and setpoint.
const std::string kCartesian =
    "<Rob Type=\"KUKA\"><RIst X=\"540.0\" Y=\"0.0\" Z=\"895.0\" A=\"-180.0\" B=\"0.0\" "
    "C=\"-180.0\"/><RSol X=\"540.0\" Y=\"0.0\" Z=\"895.0\" A=\"180.0\" B=\"0.0\" C=\"180.0\"/>"
    "<Delay D=\"100\"/><Tech C11=\"0.0\" C12=\"0.0\" C13=\"0.0\" C14=\"0.0\" C15=\"0.0\" "
    "C16=\"0.0\" C17=\"0.0\" C18=\"0.0\" C19=\"0.0\" C110=\"0.0\"/><DiL>0</DiL><Digout o1=\"0\" "
    "o2=\"0\" o3=\"0\"/><Source1>3.5</Source1><IPOC>6580928</IPOC></Rob>";

// The reference parse: the same typed state, built with pugixml's DOM.
RsiParseStatus parse_with_pugixml(const std::string& text, RsiState& out) {
  out = RsiState{};
  pugi::xml_document doc;
  if (!doc.load_string(text.c_str())) return RsiParseStatus::kSyntax;
  const pugi::xml_node rob = doc.child("Rob");
  if (!rob) return RsiParseStatus::kNotRob;
  for (const pugi::xml_attribute a : rob.attributes()) {
    const std::string n = a.name();
    if (n == "Type" || n == "TYPE" || n == "type")
      out.root_type_kuka = std::string(a.value()) == "KUKA";
  }
  const auto fill = [&](const char* name, RsiState::Field f, std::array<double, 6>& dst,
                        const char* const* attrs) {
    const pugi::xml_node e = rob.child(name);
    if (!e) return;
    out.present |= f;
    for (int i = 0; i < 6; ++i) {
      if (const auto a = e.attribute(attrs[i])) dst[static_cast<std::size_t>(i)] = a.as_double();
    }
  };
  static const char* kCart[6] = {"X", "Y", "Z", "A", "B", "C"};
  static const char* kAxes[6] = {"A1", "A2", "A3", "A4", "A5", "A6"};
  static const char* kExt[6] = {"E1", "E2", "E3", "E4", "E5", "E6"};
  fill("RIst", RsiState::kRIst, out.r_ist, kCart);
  fill("RSol", RsiState::kRSol, out.r_sol, kCart);
  fill("AIPos", RsiState::kAIPos, out.ai_pos_deg, kAxes);
  fill("ASPos", RsiState::kASPos, out.as_pos_deg, kAxes);
  fill("EIPos", RsiState::kEIPos, out.ei_pos, kExt);
  fill("ESPos", RsiState::kESPos, out.es_pos, kExt);
  if (const auto d = rob.child("Delay")) {
    out.present |= RsiState::kDelay;
    out.delay = d.attribute("D").as_llong();
  }
  const auto ipoc = rob.child("IPOC");
  if (!ipoc) return RsiParseStatus::kMissingIpoc;
  out.present |= RsiState::kIpoc;
  out.ipoc = ipoc.text().as_ullong();
  return RsiParseStatus::kOk;
}

void expect_same(const RsiState& a, const RsiState& b) {
  EXPECT_EQ(a.ipoc, b.ipoc);
  EXPECT_EQ(a.present, b.present);
  EXPECT_EQ(a.delay, b.delay);
  EXPECT_EQ(a.root_type_kuka, b.root_type_kuka);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(a.r_ist[i], b.r_ist[i]) << i;
    EXPECT_DOUBLE_EQ(a.r_sol[i], b.r_sol[i]) << i;
    EXPECT_DOUBLE_EQ(a.ai_pos_deg[i], b.ai_pos_deg[i]) << i;
    EXPECT_DOUBLE_EQ(a.as_pos_deg[i], b.as_pos_deg[i]) << i;
    EXPECT_DOUBLE_EQ(a.ei_pos[i], b.ei_pos[i]) << i;
  }
}

RsiParseStatus parse(const std::string& s, RsiState& st) { return RsiParser::parse(s, st); }

TEST(RsiParser, RealKrc4Capture) {
  RsiState s;
  ASSERT_EQ(parse(kRealCapture, s), RsiParseStatus::kOk);
  EXPECT_EQ(s.ipoc, 762192u);
  EXPECT_TRUE(s.root_type_kuka);
  EXPECT_TRUE(s.has(RsiState::kAIPos));
  EXPECT_TRUE(s.has(RsiState::kASPos));
  EXPECT_FALSE(s.has(RsiState::kRIst));
  EXPECT_DOUBLE_EQ(s.ai_pos_deg[1], -90.0);
  EXPECT_DOUBLE_EQ(s.as_pos_deg[2], 90.0);
  EXPECT_EQ(s.delay, 0);
  // Unknown elements kept by name: 10 Tech + DiL + 3 Digout + Source1.
  EXPECT_EQ(s.extra_count, 15);
  const auto* c17 = s.find_extra("Tech", "C17");
  ASSERT_NE(c17, nullptr);  // the attribute after the double space
  EXPECT_EQ(c17->value_text(), "0.0");
  const auto* src = s.find_extra("Source1");
  ASSERT_NE(src, nullptr);
  EXPECT_EQ(src->value_text(), "-19.8");
  ASSERT_NE(s.find_extra("Digout", "o3"), nullptr);
  ASSERT_NE(s.find_extra("Tech", "C110"), nullptr);
  RsiState ref;
  ASSERT_EQ(parse_with_pugixml(kRealCapture, ref), RsiParseStatus::kOk);
  expect_same(s, ref);
}

TEST(RsiParser, CartesianExampleWithFlippedAngles) {
  RsiState s;
  ASSERT_EQ(parse(kCartesian, s), RsiParseStatus::kOk);
  EXPECT_EQ(s.ipoc, 6580928u);
  EXPECT_DOUBLE_EQ(s.r_ist[0], 540.0);
  EXPECT_DOUBLE_EQ(s.r_ist[3], -180.0);
  EXPECT_DOUBLE_EQ(s.r_sol[3], 180.0);
  EXPECT_EQ(s.delay, 100);
  RsiState ref;
  ASSERT_EQ(parse_with_pugixml(kCartesian, ref), RsiParseStatus::kOk);
  expect_same(s, ref);
}

TEST(RsiParser, UppercaseTypeAttributeAsOssSimulatorsSend) {
  const std::string d =
      "<Rob TYPE=\"KUKA\"><RIst X=\"0.0\" Y=\"0.0\" Z=\"0.0\" A=\"0.0\" B=\"0.0\" C=\"0.0\"/>"
      "<AIPos A1=\"1.5\" A2=\"2\" A3=\"3\" A4=\"4\" A5=\"5\" A6=\"6\"/><Delay D=\"3\"/>"
      "<IPOC>17</IPOC></Rob>";
  RsiState s;
  ASSERT_EQ(parse(d, s), RsiParseStatus::kOk);
  EXPECT_TRUE(s.root_type_kuka);
  EXPECT_EQ(s.ipoc, 17u);
  EXPECT_DOUBLE_EQ(s.ai_pos_deg[0], 1.5);
  RsiState ref;
  ASSERT_EQ(parse_with_pugixml(d, ref), RsiParseStatus::kOk);
  expect_same(s, ref);
}

TEST(RsiParser, AnyOrderAndWhitespaceAndDeclaration) {
  const std::string d =
      "<?xml version=\"1.0\"?>\r\n<Rob  Type = 'KUKA' >\n  <IPOC> 99 </IPOC>\n"
      "  <Delay\tD=\"2\" />\n  <RIst C=\"3\" B=\"2\" A=\"1\" Z=\"-0.5\" Y=\"1e2\" X=\"+4\"/>\n"
      "</Rob >\n\n";
  RsiState s;
  ASSERT_EQ(parse(d, s), RsiParseStatus::kOk);
  EXPECT_EQ(s.ipoc, 99u);
  EXPECT_EQ(s.delay, 2);
  EXPECT_DOUBLE_EQ(s.r_ist[0], 4.0);
  EXPECT_DOUBLE_EQ(s.r_ist[1], 100.0);
  EXPECT_DOUBLE_EQ(s.r_ist[5], 3.0);
  RsiState ref;
  ASSERT_EQ(parse_with_pugixml(d, ref), RsiParseStatus::kOk);
  expect_same(s, ref);
}

// Found by tests/fuzz/fuzz_rsi_parser on its first seed (the real capture): an extra without an
// attribute (<DiL>0</DiL>) copied its empty attribute name with memcpy from a null pointer, which
// is undefined even for 0 bytes (clang's UBSan reports it; the fuzz build runs this input).
TEST(RsiParser, TextExtrasHaveAnEmptyAttributeName) {
  RsiState s;
  ASSERT_EQ(RsiParser::parse("<Rob Type=\"KUKA\"><DiL>0</DiL><IPOC>1</IPOC></Rob>", s),
            RsiParseStatus::kOk);
  ASSERT_EQ(s.extra_count, 1U);
  EXPECT_EQ(s.extras[0].element_name(), "DiL");
  EXPECT_EQ(s.extras[0].attribute_name(), "");
  EXPECT_EQ(s.extras[0].value_text(), "0");
  EXPECT_FALSE(s.extras[0].truncated);
  ASSERT_EQ(RsiParser::parse("<Rob Type=\"KUKA\"><Foo a=\"\"/><IPOC>1</IPOC></Rob>", s),
            RsiParseStatus::kOk);
  ASSERT_EQ(s.extra_count, 1U);
  EXPECT_EQ(s.extras[0].value_text(), "");
}

TEST(RsiParser, LargeIpocFitsUint64) {
  RsiState s;
  ASSERT_EQ(parse("<Rob Type=\"KUKA\"><IPOC>18446744073709551615</IPOC></Rob>", s),
            RsiParseStatus::kOk);
  EXPECT_EQ(s.ipoc, 18446744073709551615ull);
}

TEST(RsiParser, MissingIpocIsRejected) {
  RsiState s;
  EXPECT_EQ(parse("<Rob Type=\"KUKA\"><AIPos A1=\"0.0\"/><Delay D=\"0\"/></Rob>", s),
            RsiParseStatus::kMissingIpoc);
  // The empty first frame of RSI <= 2.3.
  EXPECT_EQ(parse("<Rob Type=\"KUKA\"></Rob>", s), RsiParseStatus::kMissingIpoc);
  EXPECT_EQ(parse("<Rob Type=\"KUKA\"/>", s), RsiParseStatus::kMissingIpoc);
}

TEST(RsiParser, TruncatedDatagramsAreRejectedAtEveryLength) {
  // Every proper prefix of the real capture must be rejected, never accepted with some IPOC.
  const std::string full = kRealCapture.substr(0, kRealCapture.find("</Rob>") + 6);
  for (std::size_t n = 0; n < full.size(); ++n) {
    RsiState s;
    const RsiParseStatus st = parse(full.substr(0, n), s);
    EXPECT_NE(st, RsiParseStatus::kOk) << "prefix of length " << n << " accepted";
  }
  RsiState s;
  EXPECT_EQ(parse(full.substr(0, full.size() - 3), s), RsiParseStatus::kTruncated);
}

TEST(RsiParser, MalformedVariantsAreRejected) {
  const char* bad[] = {
      "<Sen Type=\"ImFree\"><IPOC>1</IPOC></Sen>",                         // wrong root
      "<Rob Type=\"KUKA\"><IPOC>12x</IPOC></Rob>",                         // bad number
      "<Rob Type=\"KUKA\"><IPOC>-4</IPOC></Rob>",                          // negative IPOC
      "<Rob Type=\"KUKA\"><IPOC>1</IPOC><IPOC>2</IPOC></Rob>",             // duplicate IPOC
      "<Rob Type=\"KUKA\"><AIPos A1=\"abc\"/><IPOC>1</IPOC></Rob>",        // bad axis value
      "<Rob Type=\"KUKA\"><AIPos A1=\"1,5\"/><IPOC>1</IPOC></Rob>",        // decimal comma
      "<Rob Type=\"KUKA\"><Delay D=\"x\"/><IPOC>1</IPOC></Rob>",           // bad Delay
      "<Rob Type=\"KUKA\"><IPOC>1</IPOC></Rob>trailing",                   // bytes after the root
      "<Rob Type=\"KUKA\"><IPOC>1</IPC></Rob>",                            // mismatched end tag
      "<Rob Type=\"KUKA\"><A><B/></A><IPOC>1</IPOC></Rob>",                // nesting
      "<Rob Type=\"KUKA\"><AIPos A1=\"1\"A2=\"2\"/><IPOC>1</IPOC></Rob>",  // no space
      "<Rob Type=KUKA><IPOC>1</IPOC></Rob>",                               // unquoted attribute
      "   \n ",                                                            // empty
  };
  for (const char* d : bad) {
    RsiState s;
    EXPECT_NE(parse(d, s), RsiParseStatus::kOk) << d;
    // pugixml either rejects too or sees no valid Rob/IPOC for most; where it is more lenient
    // (nested extras) our stricter rule is documented in rsi_parser.hpp.
  }
}

TEST(RsiParser, SixtyFourKibibytesOfGarbage) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string garbage(64 * 1024, '\0');
  for (char& c : garbage) c = static_cast<char>(byte(rng));
  RsiState s;
  EXPECT_NE(parse(garbage, s), RsiParseStatus::kOk);
  // Garbage that starts like a datagram and then never closes.
  std::string almost = "<Rob Type=\"KUKA\"><Source1>" + std::string(64 * 1024 - 40, 'x');
  EXPECT_EQ(parse(almost, s), RsiParseStatus::kTruncated);
  // 64 KiB of repeated well-formed extras: accepted, extras capped and flagged.
  std::string many = "<Rob Type=\"KUKA\">";
  while (many.size() < 64 * 1024 - 64) many += "<DiL>1</DiL>";
  many += "<IPOC>5</IPOC></Rob>";
  ASSERT_EQ(parse(many, s), RsiParseStatus::kOk);
  EXPECT_EQ(s.ipoc, 5u);
  EXPECT_EQ(s.extra_count, RsiState::kMaxExtras);
  EXPECT_TRUE(s.extras_overflow);
}

TEST(RsiParser, AgreesWithPugixmlOnRandomisedDatagrams) {
  // Seeded random datagrams in random element order with random whitespace.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> val(-400.0, 400.0);
  std::uniform_int_distribution<int> ws(0, 3);
  const auto space = [&] { return std::string(static_cast<std::size_t>(ws(rng)), ' '); };
  for (int round = 0; round < 200; ++round) {
    std::vector<std::string> parts;
    const auto six = [&](const char* el, const char* const* names) {
      std::string e = std::string("<") + el;
      for (int i = 0; i < 6; ++i) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " %s%s=\"%.4f\"", space().c_str(), names[i], val(rng));
        e += buf;
      }
      return e + space() + "/>";
    };
    static const char* kCart[6] = {"X", "Y", "Z", "A", "B", "C"};
    static const char* kAxes[6] = {"A1", "A2", "A3", "A4", "A5", "A6"};
    parts.push_back(six("RIst", kCart));
    parts.push_back(six("RSol", kCart));
    parts.push_back(six("AIPos", kAxes));
    parts.push_back(six("ASPos", kAxes));
    parts.push_back("<Delay D=\"" + std::to_string(round % 5) + "\"/>");
    parts.push_back("<IPOC>" + std::to_string(1000 + 4 * round) + "</IPOC>");
    std::shuffle(parts.begin(), parts.end(), rng);
    std::string d = "<Rob Type=\"KUKA\">";
    for (const auto& p : parts) d += space() + p;
    d += "</Rob>\n";
    RsiState a, b;
    ASSERT_EQ(parse(d, a), RsiParseStatus::kOk) << d;
    ASSERT_EQ(parse_with_pugixml(d, b), RsiParseStatus::kOk) << d;
    expect_same(a, b);
  }
}

}  // namespace
