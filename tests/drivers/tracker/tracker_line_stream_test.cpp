// The simple line-stream format (docs/formats.md) and its link over loopback TCP.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "cellbench/tracker/line_stream_link.hpp"
#include "cellbench/tracker/line_stream_parser.hpp"
#include "cellbench/tracker/tcp_transport.hpp"

namespace {

using cellbench::tracker::LineSample;
using cellbench::tracker::LineStreamParser;
using cellbench::tracker::ToolStatus;
using Result = LineStreamParser::Result;

TEST(TrackerLineStreamParser, JsonLine) {
  LineSample s;
  std::string err;
  const std::string line =
      R"({"handle": "0A", "frame": 4294967295, "q": [1, 0, 0, 0], "p_mm": [1.5, -2, 3e2], "rms_mm": 0.02, "status": "ok"})";
  ASSERT_EQ(LineStreamParser().parse(line, s, err), Result::kSample) << err;
  EXPECT_EQ(s.tool.handle, 0x0A);
  EXPECT_EQ(s.frame, 4294967295U);
  EXPECT_EQ(s.tool.status, ToolStatus::kValid);
  EXPECT_DOUBLE_EQ(s.tool.p_tracker_tool_mm[2], 300.0);
  EXPECT_DOUBLE_EQ(s.tool.rms_mm, 0.02);
  // The same line as the JSON library writes it parses to the same sample.
  const auto j = nlohmann::json::parse(line);
  LineSample t;
  ASSERT_EQ(LineStreamParser().parse(j.dump(), t, err), Result::kSample);
  EXPECT_EQ(t.tool.p_tracker_tool_mm, s.tool.p_tracker_tool_mm);
}

TEST(TrackerLineStreamParser, JsonMissingNeedsNoPose) {
  LineSample s;
  std::string err;
  ASSERT_EQ(LineStreamParser().parse(R"({"handle":"0B","frame":7,"status":"missing"})", s, err),
            Result::kSample)
      << err;
  EXPECT_EQ(s.tool.status, ToolStatus::kMissing);
}

TEST(TrackerLineStreamParser, JsonErrorsNameTheField) {
  LineSample s;
  std::string err;
  const LineStreamParser p;
  EXPECT_EQ(p.parse(R"({"handle":"0A","frame":-1,"status":"ok"})", s, err), Result::kError);
  EXPECT_NE(err.find("'frame'"), std::string::npos) << err;
  EXPECT_EQ(
      p.parse(R"({"handle":"0A","frame":1,"status":"ok","q":[1,0,0],"p_mm":[0,0,0]})", s, err),
      Result::kError);
  EXPECT_NE(err.find("'q'"), std::string::npos) << err;
  EXPECT_EQ(p.parse(R"({"handle":"XYZ","frame":1,"status":"ok"})", s, err), Result::kError);
  EXPECT_NE(err.find("'handle'"), std::string::npos) << err;
  EXPECT_EQ(p.parse(R"({"handle":"0A","frame":1,"status":"gone"})", s, err), Result::kError);
  EXPECT_EQ(p.parse(R"({"handle":"0A", "frame":)", s, err), Result::kError);
}

TEST(TrackerLineStreamParser, CsvRowsHeaderAndComments) {
  LineSample s;
  std::string err;
  const LineStreamParser p;
  EXPECT_EQ(p.parse("frame,handle,status,qw,qx,qy,qz,x_mm,y_mm,z_mm,rms_mm", s, err),
            Result::kSkip);
  EXPECT_EQ(p.parse("# a comment", s, err), Result::kSkip);
  EXPECT_EQ(p.parse("   \r", s, err), Result::kSkip);
  ASSERT_EQ(p.parse("12,0a,ok,0.7071,0,0.7071,0,+1.25,-2.5,1e3,0.01\r", s, err), Result::kSample)
      << err;
  EXPECT_EQ(s.frame, 12U);
  EXPECT_EQ(s.tool.handle, 0x0A);
  EXPECT_DOUBLE_EQ(s.tool.q_tracker_tool[2], 0.7071);
  EXPECT_DOUBLE_EQ(s.tool.p_tracker_tool_mm[2], 1000.0);
  ASSERT_EQ(p.parse("13,0A,missing,,,,,,,,", s, err), Result::kSample) << err;
  EXPECT_EQ(s.tool.status, ToolStatus::kMissing);
  EXPECT_EQ(p.parse("14,0A,ok,1,0,0,0,1,2,x,0", s, err), Result::kError);
  EXPECT_NE(err.find("'z_mm'"), std::string::npos) << err;
  EXPECT_EQ(p.parse("15,0A,ok,1,0,0,0,1,2,3", s, err), Result::kError);
  EXPECT_NE(err.find("11 CSV fields"), std::string::npos) << err;
  EXPECT_EQ(p.parse("1.5,0A,ok,1,0,0,0,1,2,3,0", s, err), Result::kError);
  EXPECT_EQ(p.parse("16,0A,ok,1,0,0,0,1,2,nan,0", s, err), Result::kError);
}

// A loopback TCP server that sends scripted text to the first client.
class LineServer {
 public:
  LineServer() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ::listen(fd_, 1);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  LineServer(const LineServer&) = delete;
  LineServer& operator=(const LineServer&) = delete;
  ~LineServer() {
    if (thread_.joinable()) thread_.join();
    ::close(fd_);
  }
  void serve(std::string text) {
    thread_ = std::thread([this, text = std::move(text)] {
      const int c = ::accept(fd_, nullptr, nullptr);
      // Send in odd-sized pieces so lines straddle reads.
      for (std::size_t off = 0; off < text.size(); off += 37) {
        const std::string piece = text.substr(off, 37);
        (void)::write(c, piece.data(), piece.size());
      }
      char b;
      (void)::read(c, &b, 1);  // wait for the client to close
      ::close(c);
    });
  }
  [[nodiscard]] std::uint16_t port() const { return port_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::thread thread_;
};

TEST(TrackerLineStreamLink, StreamsJsonAndCsvOverTcpAndCountsBadLines) {
  LineServer server;
  std::string text = "frame,handle,status,qw,qx,qy,qz,x_mm,y_mm,z_mm,rms_mm\n";
  for (int i = 1; i <= 50; ++i) {
    text += std::to_string(i) + ",0A,ok,1,0,0,0," + std::to_string(i) + ",0,0,0.01\n";
    text += R"({"handle":"0B","frame":)" + std::to_string(i) + R"(,"q":[1,0,0,0],"p_mm":[0,0,)" +
            std::to_string(-i) + R"(],"status":"ok"})" + "\n";
  }
  text += "garbage line\n";
  text += "50,0A,ok,1,0,0,0,999,0,0,0.01\n";  // repeated frame: dropped
  server.serve(text);
  cellbench::tracker::LineStreamLinkConfig cfg;
  cfg.backoff_initial = std::chrono::milliseconds(20);
  const auto port = server.port();
  cellbench::tracker::LineStreamLink link(
      [port] { return std::make_unique<cellbench::tracker::TcpTransport>("127.0.0.1", port); },
      cfg);
  link.start();
  std::vector<cellbench::tracker::TrackerSample> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (got.size() < 100 && std::chrono::steady_clock::now() < deadline) {
    if (auto s = link.samples().pop(std::chrono::milliseconds(50))) got.push_back(*s);
  }
  ASSERT_TRUE([&] {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (std::chrono::steady_clock::now() < end) {
      const auto st = link.stats();
      if (st.garbage == 1 && st.duplicates == 1) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }());
  link.stop();
  ASSERT_EQ(got.size(), 100U);
  for (const auto& s : got) {
    ASSERT_EQ(s.tools.size(), 1U);
    const auto& t = s.tools[0];
    if (t.handle == 0x0A) {
      EXPECT_DOUBLE_EQ(t.p_tracker_tool_mm[0], static_cast<double>(s.frame));
    } else {
      EXPECT_EQ(t.handle, 0x0B);
      EXPECT_DOUBLE_EQ(t.p_tracker_tool_mm[2], -static_cast<double>(s.frame));
    }
    EXPECT_NE(t.p_tracker_tool_mm[0], 999.0);
  }
}

}  // namespace
