// TxReplyParser on arbitrary bytes. Input: one control byte (low 5 bits: which reply options
// besides 0x0001; bit 7: the rest is a payload, append its correct CRC and CR so the fuzzer gets
// past the CRC check), then the frame.
// Invariants: never throws; a malformed result points inside the frame and says why; a reply that
// parsed is written back in the TX layout (tracker_reply_codec.hpp) and parses to the same reply,
// and to the same bytes again.
#include <string>

#include "cellbench/tracker/ndi_command.hpp"
#include "cellbench/tracker/tx_reply_parser.hpp"
#include "fuzz_support.hpp"
#include "tracker_reply_codec.hpp"

using cellbench::tracker::ReplyKind;
using cellbench::tracker::TrackingReply;
using cellbench::tracker::TxReplyParser;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cellbench::fuzz::ByteReader in(data, size);
  const std::uint8_t control = in.byte();
  const std::uint16_t options = cellbench::fuzz::options_from(control);
  std::string frame(in.rest());
  if ((control & 0x80U) != 0) frame = cellbench::tracker::format_ndi_reply(frame);

  const TxReplyParser parser(options);
  TrackingReply reply;
  const cellbench::fuzz::ExactCopy exact(frame);
  const auto res = parser.parse(exact.view(), reply);
  if (res.kind == ReplyKind::kMalformed || res.kind == ReplyKind::kBadCrc) {
    FUZZ_CHECK(res.offset <= frame.size());
    FUZZ_CHECK(res.what != nullptr && res.what[0] != '\0');
  }
  if (!res.ok()) return 0;
  FUZZ_CHECK(reply.tools.size() <= 0xFF);
  FUZZ_CHECK(reply.strays.size() <= 0xFF);

  const std::string written = cellbench::fuzz::write_tx(reply, options);
  TrackingReply again;
  const auto res2 = parser.parse(written, again);
  if (!res2.ok()) {
    std::fprintf(stderr, "written TX reply rejected (%s at %zu): %s\n", res2.what, res2.offset,
                 written.c_str());
  }
  FUZZ_CHECK(res2.ok());
  FUZZ_CHECK(cellbench::fuzz::same_reply(reply, again));
  FUZZ_CHECK(cellbench::fuzz::write_tx(again, options) == written);

  // The parser reuses the reply's vectors: parsing into a used reply gives the same result.
  const auto res3 = parser.parse(exact.view(), again);
  FUZZ_CHECK(res3.ok());
  FUZZ_CHECK(cellbench::fuzz::same_reply(reply, again));
  return 0;
}
