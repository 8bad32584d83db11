// TX and BX reply parsing, 4 tools, CRC checked: replies per second on one core.
#include <benchmark/benchmark.h>

#include <cstring>
#include <string>

#include "cellbench/tracker/bx_reply_parser.hpp"
#include "cellbench/tracker/crc16.hpp"
#include "cellbench/tracker/ndi_command.hpp"
#include "cellbench/tracker/tx_reply_parser.hpp"

namespace {

using namespace cellbench::tracker;  // NOLINT(google-build-using-namespace)

// Four visible tools, as the simulator writes them.
std::string tx_reply_4_tools() {
  std::string p = "04";
  const char* handles[] = {"0A", "0B", "0C", "0D"};
  for (int i = 0; i < 4; ++i) {
    p += handles[i];
    p += "+07071-00012+07070+00003";
    p += "+050012-001234-125099";
    p += "+00801";
    p += "00000031";
    p += "0001ABC" + std::to_string(i);
    p += '\n';
  }
  p += "0000";
  return format_ndi_reply(p);
}

std::string bx_reply_4_tools() {
  std::string body;
  const auto u8 = [&](unsigned v) { body += static_cast<char>(v); };
  const auto u32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) u8((v >> (8 * k)) & 0xFF);
  };
  const auto f32 = [&](float f) {
    std::uint32_t b = 0;
    std::memcpy(&b, &f, 4);
    u32(b);
  };
  u8(4);
  for (unsigned h = 0x0A; h < 0x0E; ++h) {
    u8(h);
    u8(0x01);
    for (float f : {0.7071F, -0.0012F, 0.7070F, 0.0003F, 500.12F, -12.34F, -1250.99F, 0.0801F}) {
      f32(f);
    }
    u32(0x31);
    u32(0x1ABC0 + h);
  }
  u8(0);
  u8(0);
  std::string h("\xC4\xA5", 2);
  h += static_cast<char>(body.size() & 0xFF);
  h += static_cast<char>(body.size() >> 8);
  const std::uint16_t hc = crc16(h);
  h += static_cast<char>(hc & 0xFF);
  h += static_cast<char>(hc >> 8);
  const std::uint16_t bc = crc16(body);
  return h + body + static_cast<char>(bc & 0xFF) + static_cast<char>(bc >> 8);
}

void BM_TxParse4Tools(benchmark::State& state) {
  const std::string reply = tx_reply_4_tools();
  const TxReplyParser parser(0x0001);
  TrackingReply out;
  for (auto _ : state) {
    const auto r = parser.parse(reply, out);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(out.tools.data());
  }
  if (!parser.parse(reply, out).ok() || out.tools.size() != 4) state.SkipWithError("bad reply");
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(reply.size()));
  state.counters["reply_bytes"] = static_cast<double>(reply.size());
}
BENCHMARK(BM_TxParse4Tools);

void BM_BxParse4Tools(benchmark::State& state) {
  const std::string reply = bx_reply_4_tools();
  const BxReplyParser parser(0x0001);
  TrackingReply out;
  for (auto _ : state) {
    const auto r = parser.parse(reply, out);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(out.tools.data());
  }
  if (!parser.parse(reply, out).ok() || out.tools.size() != 4) state.SkipWithError("bad reply");
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(reply.size()));
  state.counters["reply_bytes"] = static_cast<double>(reply.size());
}
BENCHMARK(BM_BxParse4Tools);

void BM_Crc16SlicingBy8(benchmark::State& state) {
  const std::string reply = tx_reply_4_tools();
  for (auto _ : state) benchmark::DoNotOptimize(crc16(reply.data(), reply.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(reply.size()));
}
BENCHMARK(BM_Crc16SlicingBy8);

void BM_Crc16Bitwise(benchmark::State& state) {
  const std::string reply = tx_reply_4_tools();
  for (auto _ : state) benchmark::DoNotOptimize(crc16_bitwise(reply.data(), reply.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(reply.size()));
}
BENCHMARK(BM_Crc16Bitwise);

}  // namespace
