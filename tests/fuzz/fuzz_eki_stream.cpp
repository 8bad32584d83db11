// The EKI receive path on arbitrary bytes: XmlRecordSplitter cuts the stream (in chunks chosen by
// the first input byte), parse_state reads each record.
// Invariants: the records are the stream's bytes in order (only whitespace and XML declarations
// between them are dropped); a small max_record is enforced; the same records come out whether
// the stream arrives at once or in pieces (as long as neither overflowed); a CbState that parses
// writes back (write_state) to a record that parses to the same message (numbers within the
// 4 decimals write_state keeps), and that second form is a fixed point.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/kuka/eki_messages.hpp"
#include "cellbench/kuka/xml_record_splitter.hpp"
#include "fuzz_support.hpp"

namespace {

using cellbench::kuka::EkiStateMessage;
using cellbench::kuka::XmlRecordSplitter;

constexpr std::size_t kMaxRecord = 512;

struct Split {
  std::vector<std::string> records;
  bool overflowed = false;
};

template <typename Feed>
Split split(Feed&& feed) {
  XmlRecordSplitter s(kMaxRecord);
  Split out;
  feed([&](std::string_view chunk) {
    s.append(chunk);
    while (auto r = s.next()) out.records.push_back(std::move(*r));
  });
  out.overflowed = s.overflowed();
  return out;
}

bool close(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::fabs(a - b) <= 5e-5 + 1e-12 * std::fabs(a);  // write_state keeps 4 decimals
}

void check_close(const EkiStateMessage& a, const EkiStateMessage& b, bool exact) {
  FUZZ_CHECK(a.id == b.id);
  FUZZ_CHECK(a.event == b.event);
  const auto pa = a.pose.as_array();
  const auto pb = b.pose.as_array();
  for (std::size_t i = 0; i < 6; ++i) {
    FUZZ_CHECK(exact ? cellbench::fuzz::same(pa[i], pb[i]) : close(pa[i], pb[i]));
    FUZZ_CHECK(exact ? cellbench::fuzz::same(a.axes[i], b.axes[i]) : close(a.axes[i], b.axes[i]));
  }
  if (exact) FUZZ_CHECK(a.text == b.text);
}

void check_state(const std::string& record) {
  std::string err;
  const std::optional<EkiStateMessage> m = cellbench::kuka::parse_state(record, &err);
  if (!m) {
    FUZZ_CHECK(!err.empty());
    return;
  }
  const std::string written = cellbench::kuka::write_state(*m);
  const std::optional<EkiStateMessage> m2 = cellbench::kuka::parse_state(written, &err);
  if (!m2)
    std::fprintf(stderr, "write_state output rejected (%s): %s\n", err.c_str(), written.c_str());
  FUZZ_CHECK(m2.has_value());
  check_close(*m, *m2, false);
  const std::optional<EkiStateMessage> m3 =
      cellbench::kuka::parse_state(cellbench::kuka::write_state(*m2), &err);
  FUZZ_CHECK(m3.has_value());
  check_close(*m2, *m3, true);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cellbench::fuzz::ByteReader in(data, size);
  const std::uint8_t seed = in.byte();
  const std::string_view stream = in.rest();

  const Split chunked =
      split([&](const auto& f) { cellbench::fuzz::for_each_chunk(stream, seed, f); });
  const Split whole = split([&](const auto& f) { f(stream); });

  // Records appear in the stream in order and do not overlap.
  for (const Split* s : {&chunked, &whole}) {
    std::size_t from = 0;
    for (const std::string& r : s->records) {
      FUZZ_CHECK(!r.empty() && r.front() == '<' && r.back() == '>');
      FUZZ_CHECK(r.size() <= kMaxRecord);
      const std::size_t at = stream.find(r, from);
      FUZZ_CHECK(at != std::string_view::npos);
      from = at + r.size();
    }
  }
  if (!chunked.overflowed && !whole.overflowed) FUZZ_CHECK(chunked.records == whole.records);
  for (const std::string& r : whole.records) check_state(r);
  return 0;
}
