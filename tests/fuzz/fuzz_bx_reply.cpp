// BxReplyParser on arbitrary bytes. Input: one control byte (low 5 bits: which reply options
// besides 0x0001; bit 7: the rest is a body, wrap it in a correct header, length and both CRCs so
// the fuzzer gets past them), then the frame.
// Invariants: never throws; only a binary frame parses ok; a malformed result points inside the
// frame and says why; a reply that parsed is written back in the BX layout
// (tracker_reply_codec.hpp) and parses to the same reply (float32 values survive exactly), and to
// the same bytes again.
#include <string>

#include "cellbench/tracker/bx_reply_parser.hpp"
#include "fuzz_support.hpp"
#include "tracker_reply_codec.hpp"

using cellbench::tracker::BxReplyParser;
using cellbench::tracker::ReplyKind;
using cellbench::tracker::TrackingReply;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cellbench::fuzz::ByteReader in(data, size);
  const std::uint8_t control = in.byte();
  const std::uint16_t options = cellbench::fuzz::options_from(control);
  std::string frame(in.rest());
  if ((control & 0x80U) != 0 && frame.size() <= 0xFFFF) frame = cellbench::fuzz::bx_frame(frame);

  const BxReplyParser parser(options);
  TrackingReply reply;
  const cellbench::fuzz::ExactCopy exact(frame);
  const auto res = parser.parse(exact.view(), reply);
  if (res.kind == ReplyKind::kMalformed || res.kind == ReplyKind::kBadCrc) {
    FUZZ_CHECK(res.offset <= frame.size());
    FUZZ_CHECK(res.what != nullptr && res.what[0] != '\0');
  }
  if (!res.ok()) return 0;
  // Only a binary frame carries a reply: ok for an ASCII frame would hand the caller whatever
  // `reply` held before.
  FUZZ_CHECK(!frame.empty() && frame[0] == '\xC4');

  const std::string written = cellbench::fuzz::write_bx(reply, options);
  TrackingReply again;
  const auto res2 = parser.parse(written, again);
  if (!res2.ok())
    std::fprintf(stderr, "written BX reply rejected (%s at %zu)\n", res2.what, res2.offset);
  FUZZ_CHECK(res2.ok());
  FUZZ_CHECK(cellbench::fuzz::same_reply(reply, again));
  FUZZ_CHECK(cellbench::fuzz::write_bx(again, options) == written);

  const auto res3 = parser.parse(exact.view(), again);
  FUZZ_CHECK(res3.ok());
  FUZZ_CHECK(cellbench::fuzz::same_reply(reply, again));
  return 0;
}
