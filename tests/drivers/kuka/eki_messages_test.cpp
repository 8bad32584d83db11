#include "cellbench/kuka/eki_messages.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <pugixml.hpp>
#include <string>
#include <vector>

#include "cellbench/kuka/eki_client.hpp"
#include "cellbench/kuka/xml_record_splitter.hpp"

namespace {

using namespace cellbench::kuka;

TEST(EkiMessages, MoveRecordLiteral) {
  MoveCommand c;
  c.type = MotionType::kLin;
  c.target = {1000.5, -20, 750.25, 180, 0, -179.5};
  c.velocity = 250;
  c.acceleration = 1000;
  c.blend_mm = 5;
  c.tool = 2;
  c.base = 1;
  EXPECT_EQ(write_move(42, c),
            "<CbMove Id=\"42\" Type=\"2\" X=\"1000.5000\" Y=\"-20.0000\" Z=\"750.2500\" "
            "A=\"180.0000\" B=\"0.0000\" C=\"-179.5000\" Vel=\"250.0000\" Acc=\"1000.0000\" "
            "Blend=\"5.0000\" Tool=\"2\" Base=\"1\"/>");
  EXPECT_EQ(write_stop(7), "<CbStop Id=\"7\"/>");
}

TEST(EkiMessages, StateRoundTripAndEscaping) {
  EkiStateMessage m;
  m.id = 9;
  m.event = EkiEvent::kError;
  m.text = "axis A5 <limit> & \"more\"";
  m.pose = {1, 2, 3, 4, 5, 6};
  m.axes = {10, 20, 30, 40, 50, 60};
  std::string err;
  const auto back = parse_state(write_state(m), &err);
  ASSERT_TRUE(back) << err;
  EXPECT_EQ(back->id, 9u);
  EXPECT_EQ(back->event, EkiEvent::kError);
  EXPECT_EQ(back->text, m.text);
  EXPECT_DOUBLE_EQ(back->pose.z_mm, 3.0);
  EXPECT_DOUBLE_EQ(back->axes[5], 60.0);
  // EKI may write the element with an end tag instead of '/>'.
  const auto alt = parse_state("<CbState Id=\"3\" Event=\"reached\" Text=\"\"></CbState>", &err);
  ASSERT_TRUE(alt) << err;
  EXPECT_EQ(alt->event, EkiEvent::kReached);
}

// Found by tests/fuzz/fuzz_eki_stream: a state with A5="-2777...7100" (a 129-digit number, which
// parse_state accepts) was written back with A5="" because the number did not fit write_state's
// buffer, so the record no longer parsed. Fixed notation now fits any double.
TEST(EkiMessages, HugeValuesSurviveTheRoundTrip) {
  const std::string a5 = "-2" + std::string(125, '7') + "100";
  std::string err;
  const auto m =
      parse_state("<CbState Id=\"1\" Event=\"accepted\" Text=\"\" A5=\"" + a5 + "\"/>", &err);
  ASSERT_TRUE(m) << err;
  for (const double v : {m->axes[4], std::numeric_limits<double>::max(),
                         -std::numeric_limits<double>::max(), 1e59, -1e300}) {
    EkiStateMessage s;
    s.pose.z_mm = v;
    s.axes[4] = v;
    const auto back = parse_state(write_state(s), &err);
    ASSERT_TRUE(back) << err << ": " << write_state(s);
    EXPECT_EQ(back->pose.z_mm, v);
    EXPECT_EQ(back->axes[4], v);
    MoveCommand c;
    c.target.x_mm = v;
    EXPECT_EQ(write_move(1, c).find("X=\"\""), std::string::npos);
  }
}

TEST(EkiMessages, BadStatesAreRejectedWithAReason) {
  std::string err;
  EXPECT_FALSE(parse_state("<CbState Event=\"reached\"/>", &err));
  EXPECT_NE(err.find("Id"), std::string::npos);
  EXPECT_FALSE(parse_state("<CbState Id=\"1\" Event=\"done\"/>", &err));
  EXPECT_NE(err.find("done"), std::string::npos);
  EXPECT_FALSE(parse_state("<CbState Id=\"1\" Event=\"reached\" X=\"1,5\"/>", &err));
  EXPECT_FALSE(parse_state("<Other/>", &err));
  EXPECT_FALSE(parse_state("<CbState Id=\"1\"", &err));
}

TEST(XmlRecordSplitter, SplitsRecordsAcrossArbitraryChunks) {
  const std::string stream =
      "<CbState Id=\"1\" Event=\"accepted\" Text=\"a/>b\"/>\r\n"
      "<?xml version=\"1.0\"?><CbState Id=\"2\" Event=\"x\">text</CbState >\n<CbStop Id=\"3\"/>";
  for (std::size_t chunk = 1; chunk <= stream.size(); ++chunk) {
    XmlRecordSplitter s;
    std::vector<std::string> out;
    for (std::size_t i = 0; i < stream.size(); i += chunk) {
      s.append(stream.substr(i, chunk));
      while (auto r = s.next()) out.push_back(*r);
    }
    ASSERT_EQ(out.size(), 3u) << "chunk " << chunk;
    EXPECT_EQ(out[0], "<CbState Id=\"1\" Event=\"accepted\" Text=\"a/>b\"/>");
    EXPECT_EQ(out[1], "<CbState Id=\"2\" Event=\"x\">text</CbState >");
    EXPECT_EQ(out[2], "<CbStop Id=\"3\"/>");
    EXPECT_FALSE(s.overflowed());
  }
}

TEST(XmlRecordSplitter, OverflowAndGarbage) {
  XmlRecordSplitter s(64);
  s.append("<CbState Id=\"1\" Text=\"" + std::string(100, 'x'));
  EXPECT_FALSE(s.next());
  EXPECT_TRUE(s.overflowed());
  XmlRecordSplitter g;
  g.append("hello <CbStop Id=\"1\"/>");
  EXPECT_FALSE(g.next());
  EXPECT_TRUE(g.overflowed());
}

// Found by tests/fuzz/fuzz_eki_stream: a record longer than max_record was refused when it came
// in pieces but delivered when one read carried all of it.
TEST(XmlRecordSplitter, LimitHoldsForACompleteRecordInOneRead) {
  const std::string record =
      "<CbState Id=\"1\" Event=\"accepted\" Text=\"" + std::string(60, 'x') + "\"/>";
  XmlRecordSplitter whole(64);
  whole.append(record);
  EXPECT_FALSE(whole.next());
  EXPECT_TRUE(whole.overflowed());
  XmlRecordSplitter pieces(64);
  for (char c : record) pieces.append(std::string(1, c));
  EXPECT_FALSE(pieces.next());
  EXPECT_TRUE(pieces.overflowed());
  XmlRecordSplitter fits(record.size());
  fits.append(record);
  EXPECT_EQ(fits.next(), record);
}

TEST(EkiClientLimits, EachViolationNamesTheLimit) {
  MotionLimits l;
  MoveCommand c;
  c.target = {500, 0, 800, 0, 90, 0};
  EXPECT_NO_THROW(EkiClient::validate(c, l));
  const auto expect_refusal = [&](MoveCommand bad, const std::string& what) {
    try {
      EkiClient::validate(bad, l);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const EkiCommandRejected& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  MoveCommand b = c;
  b.target.x_mm = 5000;
  expect_refusal(b, "target X");
  b = c;
  b.target.c_deg = 200;
  expect_refusal(b, "target C");
  b = c;
  b.velocity = 150;  // PTP > 100 %
  expect_refusal(b, "PTP velocity");
  b = c;
  b.type = MotionType::kLin;
  b.velocity = 2000;
  expect_refusal(b, "LIN velocity");
  b = c;
  b.acceleration = 0;
  expect_refusal(b, "PTP acceleration");
  b = c;
  b.blend_mm = 1000;
  expect_refusal(b, "blending distance");
  b = c;
  b.tool = 17;
  expect_refusal(b, "tool number");
  b = c;
  b.target.y_mm = std::numeric_limits<double>::quiet_NaN();
  expect_refusal(b, "target Y");
}

TEST(EkiClient, RefusesWhenNotConnected) {
  EkiClientConfig cfg;
  cfg.port = 1;  // nothing listens there; the client keeps retrying in the background
  cfg.reconnect_initial_s = 0.01;
  cfg.reconnect_max_s = 0.05;
  EkiClient c(cfg);
  c.start();
  MoveCommand m;
  m.target = {500, 0, 800, 0, 90, 0};
  EXPECT_THROW(c.move(m), EkiCommandRejected);
  EXPECT_FALSE(c.connected());
  c.shutdown();  // never hangs while reconnecting
}

}  // namespace
