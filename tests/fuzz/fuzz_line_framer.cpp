// LineFramer (the control API's request framing) on an arbitrary byte stream. Input: one byte for
// the line limit (1..64 bytes, small so the limit is hit), one for how the stream is cut into
// reads, then the stream.
// Invariants: the framer reports exactly what a one-line-at-a-time model of its contract says
// (each '\n'-terminated line, one trailing '\r' removed, is delivered if it fits the limit and
// reported oversized once otherwise, an unterminated tail as soon as it cannot fit), whatever the
// read boundaries; pending() is the model's incomplete tail.
#include <string>
#include <vector>

#include "cellbench/daemon/line_framer.hpp"
#include "fuzz_support.hpp"

namespace {

struct Event {
  bool oversized;
  std::string line;
  bool operator==(const Event& o) const { return oversized == o.oversized && line == o.line; }
};

std::vector<Event> model(std::string_view s, std::size_t max, std::size_t& pending) {
  std::vector<Event> out;
  for (;;) {
    const std::size_t nl = s.find('\n');
    if (nl == std::string_view::npos) break;
    std::string_view line = s.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > max) {
      out.push_back({true, {}});
    } else {
      out.push_back({false, std::string(line)});
    }
    s.remove_prefix(nl + 1);
  }
  // The framer keeps up to max + 1 bytes (room for a '\r'); beyond that it has reported the line
  // oversized already and discards the rest of it.
  pending = s.size() <= max + 1 ? s.size() : 0;
  if (s.size() > max + 1) out.push_back({true, {}});
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cellbench::fuzz::ByteReader in(data, size);
  const std::size_t max = 1 + in.byte() % 64;
  const std::uint8_t seed = in.byte();
  const std::string_view stream = in.rest();

  std::size_t want_pending = 0;
  const std::vector<Event> want = model(stream, max, want_pending);

  cellbench::daemon::LineFramer framer(max);
  std::vector<Event> got;
  cellbench::fuzz::for_each_chunk(stream, seed, [&](std::string_view chunk) {
    framer.feed(
        chunk,
        [&](std::string_view line) {
          FUZZ_CHECK(line.size() <= max);
          FUZZ_CHECK(line.find('\n') == std::string_view::npos);
          got.push_back({false, std::string(line)});
        },
        [&] {
          got.push_back({true, {}});
        });
  });
  FUZZ_CHECK(got == want);
  FUZZ_CHECK(framer.pending() == want_pending);
  return 0;
}
