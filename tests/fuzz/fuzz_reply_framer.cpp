// ReplyFramer on an arbitrary byte stream, fed in chunks chosen by the first input byte, each
// frame then parsed as NdiSession does (ASCII as TX, binary as BX).
// Invariants: every byte is accounted for (frames + buffered + dropped as overflow == input); the
// frames are the stream's bytes in order; an ASCII frame ends at its first CR; a binary frame
// starts C4 A5 and is either its 6-byte header (bad header CRC) or header length + 8 bytes; the
// same frames come out whether the stream arrives at once or in pieces (when nothing overflowed).
#include <optional>
#include <string>
#include <vector>

#include "cellbench/tracker/bx_reply_parser.hpp"
#include "cellbench/tracker/reply_framer.hpp"
#include "cellbench/tracker/tx_reply_parser.hpp"
#include "fuzz_support.hpp"

namespace {

using cellbench::tracker::ReplyFrame;
using cellbench::tracker::ReplyFramer;

constexpr std::size_t kMaxFrame = 300;  // small, so overflow is reached

struct Framed {
  std::vector<std::pair<ReplyFrame::Kind, std::string>> frames;
  std::uint64_t overflow = 0;
  std::size_t buffered = 0;
};

template <typename Feed>
Framed frame_all(Feed&& feed) {
  ReplyFramer f(kMaxFrame);
  Framed out;
  feed([&](std::string_view chunk) {
    f.append(chunk);
    while (const std::optional<ReplyFrame> fr = f.next()) {
      out.frames.emplace_back(fr->kind, std::string(fr->bytes));
    }
  });
  out.overflow = f.overflow_bytes();
  out.buffered = f.buffered();
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cellbench::fuzz::ByteReader in(data, size);
  const std::uint8_t seed = in.byte();
  const std::string_view stream = in.rest();

  const Framed chunked =
      frame_all([&](const auto& f) { cellbench::fuzz::for_each_chunk(stream, seed, f); });
  const Framed whole = frame_all([&](const auto& f) { f(stream); });

  for (const Framed* fr : {&chunked, &whole}) {
    std::size_t total = fr->buffered + fr->overflow;
    std::size_t from = 0;
    for (const auto& [kind, bytes] : fr->frames) {
      FUZZ_CHECK(!bytes.empty());
      total += bytes.size();
      if (kind == ReplyFrame::Kind::kAscii) {
        FUZZ_CHECK(bytes.back() == '\r' && bytes.find('\r') == bytes.size() - 1);
      } else {
        FUZZ_CHECK(bytes.size() >= 6 && bytes[0] == '\xC4' && bytes[1] == '\xA5');
        const std::size_t len =
            static_cast<unsigned char>(bytes[2]) |
            (static_cast<std::size_t>(static_cast<unsigned char>(bytes[3])) << 8U);
        FUZZ_CHECK(bytes.size() == 6 || bytes.size() == len + 8);
      }
      const std::size_t at = stream.find(bytes, from);
      FUZZ_CHECK(at != std::string_view::npos);
      if (fr->overflow == 0) FUZZ_CHECK(at == from);  // nothing dropped: frames are contiguous
      from = at + bytes.size();
    }
    FUZZ_CHECK(total == stream.size());
  }
  if (chunked.overflow == 0 && whole.overflow == 0) {
    FUZZ_CHECK(chunked.frames == whole.frames);
    FUZZ_CHECK(chunked.buffered == whole.buffered);
  }

  const cellbench::tracker::TxReplyParser tx(0x1001);
  const cellbench::tracker::BxReplyParser bx(0x1001);
  cellbench::tracker::TrackingReply reply;
  for (const auto& [kind, bytes] : whole.frames) {
    const cellbench::fuzz::ExactCopy exact(bytes);  // the framer's buffer has slack
    const auto r = kind == ReplyFrame::Kind::kAscii ? tx.parse(exact.view(), reply)
                                                    : bx.parse(exact.view(), reply);
    FUZZ_CHECK(r.offset <= bytes.size());
  }
  return 0;
}
