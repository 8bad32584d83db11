// The controller-side files in drivers/kuka/krc must match what the driver sends and expects.
#include <gtest/gtest.h>

#include <fstream>
#include <pugixml.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "cellbench/kuka/eki_client.hpp"
#include "cellbench/kuka/eki_messages.hpp"
#include "cellbench/kuka/rsi_link.hpp"
#include "cellbench/sim_krc/rsi_ethernet_config.hpp"

namespace {

using namespace cellbench;

const std::string kDir = CELLBENCH_KRC_DIR;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::set<std::string> attribute_paths(const std::string& record) {
  pugi::xml_document doc;
  EXPECT_TRUE(doc.load_string(record.c_str())) << record;
  std::set<std::string> out;
  const auto root = doc.first_child();
  for (const auto a : root.attributes()) out.insert(std::string(root.name()) + "/@" + a.name());
  return out;
}

class KrcFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(eki_.load_file((kDir + "/CellbenchEki.xml").c_str()));
    src_ = slurp(kDir + "/cellbench.src");
    dat_ = slurp(kDir + "/cellbench.dat");
  }
  std::set<std::string> tags(const char* section) {
    std::set<std::string> out;
    for (const auto e : eki_.child("ETHERNETKRL").child(section).child("XML").children("ELEMENT")) {
      const std::string tag = e.attribute("Tag").value();
      if (tag.find("/@") != std::string::npos) out.insert(tag);
    }
    return out;
  }
  pugi::xml_document eki_;
  std::string src_, dat_;
};

TEST_F(KrcFiles, EkiPortProtocolAndServerRole) {
  const auto cfg = eki_.child("ETHERNETKRL").child("CONFIGURATION");
  EXPECT_EQ(std::stoi(cfg.child("INTERNAL").child_value("PORT")), kuka::EkiProtocol::kDefaultPort);
  EXPECT_STREQ(cfg.child("INTERNAL").child_value("PROTOCOL"), "TCP");
  EXPECT_STREQ(cfg.child("EXTERNAL").child_value("TYPE"), "Client");  // the PC is the client
  EXPECT_EQ(kuka::EkiClientConfig{}.port, kuka::EkiProtocol::kDefaultPort);
  // The BUFFSIZE must hold the longest record the driver sends.
  kuka::MoveCommand big;
  big.target = {-1234.5678, -1234.5678, -1234.5678, -179.9999, -89.9999, -179.9999};
  EXPECT_LT(kuka::write_move(4294967295u, big).size(),
            std::stoul(cfg.child("INTERNAL").child("BUFFSIZE").attribute("Limit").value()));
}

TEST_F(KrcFiles, EkiReceiveTagsAreExactlyWhatTheDriverWrites) {
  std::set<std::string> written = attribute_paths(kuka::write_move(1, kuka::MoveCommand{}));
  const auto stop = attribute_paths(kuka::write_stop(2));
  written.insert(stop.begin(), stop.end());
  EXPECT_EQ(tags("RECEIVE"), written);
}

TEST_F(KrcFiles, EkiSendTagsAreExactlyWhatTheDriverParses) {
  EXPECT_EQ(tags("SEND"), attribute_paths(kuka::write_state(kuka::EkiStateMessage{})));
}

TEST_F(KrcFiles, KrlUsesEveryConfiguredTagAndFlag) {
  const std::string name = kuka::EkiProtocol::kConfigName;
  EXPECT_NE(src_.find("EKI_Init(\"" + name + "\")"), std::string::npos);
  EXPECT_NE(src_.find("EKI_Open(\"" + name + "\")"), std::string::npos);
  for (const auto& t : tags("RECEIVE")) {
    const std::regex get("EKI_Get(Int|Real)\\(\"" + name + "\", \"" + t + "\"");
    EXPECT_TRUE(std::regex_search(src_, get)) << "KRL never reads " << t;
  }
  for (const auto& t : tags("SEND")) {
    const std::regex set("EKI_Set(Int|Real|String)\\(\"" + name + "\", \"" + t + "\"");
    EXPECT_TRUE(std::regex_search(src_, set)) << "KRL never writes " << t;
  }
  EXPECT_NE(src_.find("EKI_Send(\"" + name + "\", \"" + kuka::EkiProtocol::kStateRecord + "\")"),
            std::string::npos);
  // Event flags: Set_Flag numbers in the config are the $FLAG the program waits on.
  for (const auto e : eki_.child("ETHERNETKRL").child("RECEIVE").child("XML").children("ELEMENT")) {
    if (const auto f = e.attribute("Set_Flag")) {
      EXPECT_NE(src_.find(std::string("$FLAG[") + f.value() + "]"), std::string::npos)
          << e.attribute("Tag").value();
    }
  }
  // Every event name and text the program sends is one the driver knows.
  for (const char* ev : {"accepted", "started", "reached", "error"}) {
    EXPECT_NE(src_.find(std::string("\"CbState/@Event\", \"") + ev + "\""), std::string::npos);
  }
  // Move types.
  EXPECT_NE(src_.find("(cb_type == " + std::to_string(kuka::EkiProtocol::kTypePtp) + ")"),
            std::string::npos);
  // Every cb_ variable the program uses is declared in the .dat or locally.
  const std::regex var("\\bcb_[a-z_]+\\b");
  std::set<std::string> used;
  for (auto it = std::sregex_iterator(src_.begin(), src_.end(), var); it != std::sregex_iterator();
       ++it) {
    used.insert(it->str());
  }
  for (const auto& v : used) {
    const bool routine = src_.find("DEF " + v + "(") != std::string::npos;
    const bool declared = std::regex_search(dat_, std::regex("DECL (INT|REAL) " + v + "\\b"));
    EXPECT_TRUE(routine || declared) << v << " is neither a routine nor declared in cellbench.dat";
  }
}

TEST_F(KrcFiles, RsiConfigMatchesDriverDefaultsAndSimulator) {
  const auto cfg = sim_krc::RsiEthernetConfig::load_file(kDir + "/cellbench_rsi_ethernet.xml");
  const kuka::RsiLinkConfig link;
  EXPECT_EQ(cfg.port, link.bind_port);
  EXPECT_EQ(cfg.sentype, link.writer.sentype);
  EXPECT_FALSE(cfg.only_send);
  // RECEIVE: exactly the correction element/attributes the writer sends, held on late replies.
  const char* cart[6] = {"X", "Y", "Z", "A", "B", "C"};
  ASSERT_EQ(cfg.receive.size(), 6u);
  ASSERT_TRUE(link.writer.cartesian);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(cfg.receive[i].tag, link.writer.correction_tag + "." + cart[i]);
    EXPECT_TRUE(cfg.receive[i].holdon);
    EXPECT_EQ(cfg.receive[i].indx, std::to_string(i + 1));
  }
  EXPECT_TRUE(link.writer.stop_tag.empty());  // no Stop channel configured
  // SEND: the simulator's default is the shipped file.
  const auto def = sim_krc::RsiEthernetConfig::cellbench_default();
  ASSERT_EQ(cfg.send.size(), def.send.size());
  for (std::size_t i = 0; i < def.send.size(); ++i) EXPECT_EQ(cfg.send[i].tag, def.send[i].tag);
  ASSERT_EQ(cfg.receive.size(), def.receive.size());
  for (std::size_t i = 0; i < def.receive.size(); ++i) {
    EXPECT_EQ(cfg.receive[i].tag, def.receive[i].tag);
  }
  // The program creates and starts the context named in INSTALL.md.
  EXPECT_NE(src_.find("RSI_CREATE(\"cellbench_rsi\""), std::string::npos);
  EXPECT_NE(src_.find("RSI_ON(#ABSOLUTE, #IPO_FAST)"), std::string::npos);
  EXPECT_NE(slurp(kDir + "/INSTALL.md").find("cellbench_rsi_ethernet.xml"), std::string::npos);
}

}  // namespace
