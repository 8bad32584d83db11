#include "cellbench/daemon/line_framer.hpp"

#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using cellbench::daemon::LineFramer;

struct Collected {
  std::vector<std::string> lines;
  int oversized = 0;
};

Collected feed_chunks(LineFramer& f, const std::string& data,
                      const std::vector<std::size_t>& cuts) {
  Collected c;
  std::size_t pos = 0;
  for (const std::size_t n : cuts) {
    f.feed(
        std::string_view(data).substr(pos, n), [&](std::string_view l) { c.lines.emplace_back(l); },
        [&] { ++c.oversized; });
    pos += n;
  }
  f.feed(
      std::string_view(data).substr(pos), [&](std::string_view l) { c.lines.emplace_back(l); },
      [&] { ++c.oversized; });
  return c;
}

TEST(LineFramer, SplitsLinesAndStripsCr) {
  LineFramer f(100);
  const auto c = feed_chunks(f, "a\r\nbc\n\nd", {1, 2, 1});
  EXPECT_EQ(c.lines, (std::vector<std::string>{"a", "bc", ""}));
  EXPECT_EQ(f.pending(), 1U);
  EXPECT_EQ(c.oversized, 0);
}

TEST(LineFramer, LimitIsExactAndTheStreamRecovers) {
  LineFramer f(10);
  const std::string data = std::string(10, 'x') + "\n" + std::string(10, 'y') + "\r\n" +
                           std::string(11, 'z') + "\n" + "ok\n" + std::string(50, 'w') + "\n" +
                           "end\n";
  const auto c = feed_chunks(f, data, {3, 7, 1, 5});
  EXPECT_EQ(c.lines,
            (std::vector<std::string>{std::string(10, 'x'), std::string(10, 'y'), "ok", "end"}));
  EXPECT_EQ(c.oversized, 2);
  EXPECT_EQ(f.pending(), 0U);
}

TEST(LineFramer, OversizedIsReportedBeforeItsNewlineArrives) {
  LineFramer f(4);
  int oversized = 0;
  f.feed(
      "abcdefgh", [](std::string_view) { FAIL(); }, [&] { ++oversized; });
  EXPECT_EQ(oversized, 1);
  f.feed(
      "ijk", [](std::string_view) { FAIL(); }, [&] { ++oversized; });
  EXPECT_EQ(oversized, 1);  // once per line
  std::vector<std::string> lines;
  f.feed(
      "\nab\n", [&](std::string_view l) { lines.emplace_back(l); }, [&] { ++oversized; });
  EXPECT_EQ(lines, std::vector<std::string>{"ab"});
}

// Oracle: std::getline on the whole text, for random texts and random chunkings (seeded).
TEST(LineFramer, MatchesGetlineOnRandomChunking) {
  std::mt19937 rng(9283);
  std::uniform_int_distribution<int> ch(0, 9);
  for (int round = 0; round < 200; ++round) {
    std::string text;
    const int len = std::uniform_int_distribution<int>(0, 400)(rng);
    for (int i = 0; i < len; ++i) {
      const int c = ch(rng);
      text += c == 0 ? '\n' : static_cast<char>('a' + c);
    }
    text += '\n';
    std::vector<std::string> expected;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) expected.push_back(line);
    std::vector<std::size_t> cuts;
    std::size_t total = 0;
    while (total < text.size()) {
      const auto n = static_cast<std::size_t>(std::uniform_int_distribution<int>(0, 40)(rng));
      cuts.push_back(std::min(n, text.size() - total));
      total += cuts.back();
    }
    LineFramer f(1000);
    const auto c = feed_chunks(f, text, cuts);
    ASSERT_EQ(c.lines, expected) << "round " << round;
  }
}

}  // namespace
