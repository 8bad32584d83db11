#include "cellbench/kuka/rsi_writer.hpp"

#include <gtest/gtest.h>

#include <clocale>
#include <cmath>
#include <pugixml.hpp>
#include <stdexcept>
#include <string>

#include "cellbench/kuka/correction_limiter.hpp"

namespace {

using cellbench::kuka::CorrectionLimiter;
using cellbench::kuka::CorrectionLimits;
using cellbench::kuka::RsiWriter;
using cellbench::kuka::RsiWriterConfig;

std::string write(const RsiWriter& w, std::uint64_t ipoc, std::array<double, 6> c, bool stop) {
  std::array<char, RsiWriter::kMaxReply> buf{};
  const std::size_t n = w.write(ipoc, c, stop, buf);
  return std::string(buf.data(), n);
}

TEST(RsiWriter, CartesianRKorrEchoesIpoc) {
  RsiWriterConfig cfg;  // ImFree, RKorr, Cartesian, 4 decimals
  const RsiWriter w(cfg);
  EXPECT_EQ(write(w, 762192, {0, 0, 0, 0, 0, 0}, false),
            "<Sen Type=\"ImFree\"><RKorr X=\"0.0000\" Y=\"0.0000\" Z=\"0.0000\" A=\"0.0000\" "
            "B=\"0.0000\" C=\"0.0000\"/><IPOC>762192</IPOC></Sen>");
}

TEST(RsiWriter, AxisAkWithStopAsKroshu) {
  RsiWriterConfig cfg;
  cfg.sentype = "KROSHU";
  cfg.correction_tag = "AK";
  cfg.cartesian = false;
  cfg.stop_tag = "Stop";
  cfg.decimals = 6;
  const RsiWriter w(cfg);
  EXPECT_EQ(write(w, 18446744073709551615ull, {-1, -1, -1, -1, -1, -1}, true),
            "<Sen Type=\"KROSHU\"><Stop>1</Stop><AK A1=\"-1.000000\" A2=\"-1.000000\" "
            "A3=\"-1.000000\" A4=\"-1.000000\" A5=\"-1.000000\" A6=\"-1.000000\"/>"
            "<IPOC>18446744073709551615</IPOC></Sen>");
}

TEST(RsiWriter, NumbersIgnoreTheLocale) {
  const char* old = std::setlocale(LC_NUMERIC, nullptr);
  const std::string saved = old ? old : "C";
  // de_DE may be missing on the machine; then the check still runs in the C locale.
  std::setlocale(LC_NUMERIC, "de_DE.UTF-8");
  const RsiWriter w(RsiWriterConfig{});
  const std::string s = write(w, 1, {1.25, -0.5, 0, 0, 0, 1e-9}, false);
  std::setlocale(LC_NUMERIC, saved.c_str());
  EXPECT_NE(s.find("X=\"1.2500\""), std::string::npos) << s;
  EXPECT_NE(s.find("Y=\"-0.5000\""), std::string::npos) << s;
  EXPECT_NE(s.find("C=\"0.0000\""), std::string::npos) << s;
  EXPECT_EQ(s.find(','), std::string::npos);
}

TEST(RsiWriter, OutputIsWellFormedXmlPugixmlReadsBack) {
  RsiWriterConfig cfg;
  cfg.correction_tag = "AKorr";
  cfg.cartesian = false;
  const RsiWriter w(cfg);
  const std::string s = write(w, 4242, {0.1, 0.2, 0.3, -0.4, 0.5, 0.6}, false);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(s.c_str()));
  const auto sen = doc.child("Sen");
  EXPECT_STREQ(sen.attribute("Type").value(), "ImFree");
  EXPECT_DOUBLE_EQ(sen.child("AKorr").attribute("A4").as_double(), -0.4);
  EXPECT_EQ(sen.child("IPOC").text().as_ullong(), 4242u);
}

TEST(RsiWriter, TooSmallBufferGivesZero) {
  const RsiWriter w(RsiWriterConfig{});
  std::array<char, 40> small{};
  EXPECT_EQ(w.write(1, {}, false, small), 0u);
}

TEST(RsiWriter, RejectsBadNames) {
  RsiWriterConfig cfg;
  cfg.sentype = "Im Free";
  EXPECT_THROW(RsiWriter{cfg}, std::invalid_argument);
  cfg.sentype = "ImFree";
  cfg.correction_tag = "R<K";
  EXPECT_THROW(RsiWriter{cfg}, std::invalid_argument);
}

TEST(CorrectionLimiter, StepAndTotalLimits) {
  CorrectionLimiter lim(CorrectionLimits{0.5, 2.0});
  bool clamped = false;
  auto c = lim.step({10, -0.2, 0, 0, 0, 0}, &clamped);
  EXPECT_TRUE(clamped);
  EXPECT_DOUBLE_EQ(c[0], 0.5);
  EXPECT_DOUBLE_EQ(c[1], -0.2);
  for (int i = 0; i < 10; ++i) c = lim.step({10, -0.2, 0, 0, 0, 0}, &clamped);
  EXPECT_DOUBLE_EQ(c[0], 2.0);  // total limit
  EXPECT_TRUE(clamped);
  c = lim.step({1.8, -0.2, 0, 0, 0, 0}, &clamped);
  EXPECT_DOUBLE_EQ(c[0], 1.8);
  EXPECT_FALSE(clamped);
  c = lim.step({std::nan(""), 0, 0, 0, 0, 0}, &clamped);  // NaN keeps the current value
  EXPECT_DOUBLE_EQ(c[0], 1.8);
  EXPECT_THROW(CorrectionLimiter(CorrectionLimits{-1.0, 1.0}), std::invalid_argument);
}

}  // namespace
