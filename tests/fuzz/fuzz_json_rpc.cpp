// The control API's request path on arbitrary bytes, without sockets: LineFramer cuts the stream
// into lines as a connection does, JsonRpcDispatcher answers each one from a registry of methods
// shaped like the daemon's (auth, params checked with RpcParams, handlers that throw).
// Input: one control byte (bit 0: session starts authenticated; bit 1: 64-byte line limit instead
// of the daemon's 1 MiB), then the stream.
// Invariants: handle_line never throws; every response is valid JSON and a well-formed JSON-RPC
// 2.0 response (jsonrpc, id, exactly one of result / error{code, message}); a line that is not
// JSON gets -32700 with id null, one nested deeper than kMaxDepth too; a request with a valid id
// gets exactly one response with that id; a valid notification gets none; a batch gets at most one
// response per element.
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cellbench/daemon/json_rpc_dispatcher.hpp"
#include "cellbench/daemon/line_framer.hpp"
#include "cellbench/daemon/method_registry.hpp"
#include "cellbench/daemon/rpc_error.hpp"
#include "fuzz_support.hpp"
#include "rpc_params.hpp"

namespace {

using cellbench::daemon::JsonRpcDispatcher;
using cellbench::daemon::MethodRegistry;
using cellbench::daemon::RpcError;
using cellbench::daemon::RpcParams;
using cellbench::daemon::RpcSession;
using nlohmann::json;
namespace rpc_code = cellbench::daemon::rpc_code;

class FakeSession : public RpcSession {
 public:
  explicit FakeSession(bool authenticated) : authenticated_(authenticated) {}
  [[nodiscard]] std::uint64_t id() const override { return 7; }
  [[nodiscard]] std::string peer() const override { return "fuzz"; }
  [[nodiscard]] bool authenticated() const override { return authenticated_; }
  void set_authenticated() override { authenticated_ = true; }
  [[nodiscard]] const std::set<std::string>& topics() const override { return topics_; }
  void subscribe(const std::string& topic) override { topics_.insert(topic); }
  void unsubscribe(const std::string& topic) override { topics_.erase(topic); }

 private:
  bool authenticated_;
  std::set<std::string> topics_;
};

MethodRegistry make_registry() {
  MethodRegistry r;
  r.add(
      "auth",
      [](const json& params, RpcSession& s) {
        RpcParams p(params, {"token"});
        if (*p.string("token", true, 256) != "fuzz-token-0123456789") {
          throw RpcError(rpc_code::kUnauthorized, "Unauthorized: wrong token");
        }
        s.set_authenticated();
        return json{{"authenticated", true}};
      },
      "authenticate", false);
  r.add(
      "ping",
      [](const json& params, RpcSession&) {
        RpcParams p(params, {});
        return json("pong");
      },
      "ping");
  r.add(
      "subscribe",
      [](const json& params, RpcSession& s) {
        RpcParams p(params, {"topics"});
        const auto topics = *p.strings("topics", true);
        for (const auto& t : topics) {
          if (t != "samples" && t != "metrics" && t != "run") {
            throw RpcParams::invalid("unknown topic '" + t + "'");
          }
          s.subscribe(t);
        }
        return json{{"topics", s.topics()}};
      },
      "subscribe");
  r.add(
      "runs.list",
      [](const json& params, RpcSession&) {
        RpcParams p(params, {"limit", "offset"});
        const auto limit = p.integer("limit", 1, 1000, false).value_or(50);
        const auto offset = p.integer("offset", 0, 1000000000, false).value_or(0);
        return json{{"limit", limit}, {"offset", offset}, {"runs", json::array()}};
      },
      "list runs");
  r.add(
      "move",
      [](const json& params, RpcSession&) {
        RpcParams p(params, {"target", "velocity", "lin", "name"});
        const auto target = p.numbers("target", 6, 1e4, true);
        const auto v = p.number("velocity", 0.0, 100.0, false, true);
        const auto lin = p.boolean("lin", false);
        const auto name = p.string("name", false, 64);
        return json{{"target", *target},
                    {"velocity", v.value_or(10.0)},
                    {"lin", lin.value_or(false)},
                    {"name", name.value_or("")}};
      },
      "move");
  r.add(
      "echo", [](const json& params, RpcSession&) { return params; }, "echo the params");
  r.add(
      "internal",
      [](const json&, RpcSession&) -> json { throw std::runtime_error("handler failed"); },
      "throws");
  return r;
}

bool valid_id(const json& id) { return id.is_string() || id.is_number() || id.is_null(); }

void check_response(const json& r) {
  FUZZ_CHECK(r.is_object());
  FUZZ_CHECK(r.contains("jsonrpc") && r["jsonrpc"] == "2.0");
  FUZZ_CHECK(r.contains("id") && valid_id(r["id"]));
  FUZZ_CHECK(r.contains("result") != r.contains("error"));
  FUZZ_CHECK(r.size() == 3);
  if (r.contains("error")) {
    const json& e = r["error"];
    FUZZ_CHECK(e.is_object() && e.contains("code") && e["code"].is_number_integer());
    FUZZ_CHECK(e.contains("message") && e["message"].is_string());
  }
}

/// A request object the dispatcher must answer silently (a valid notification).
bool valid_notification(const json& q) {
  if (!q.is_object() || q.contains("id")) return false;
  if (!q.contains("jsonrpc") || q["jsonrpc"] != "2.0") return false;
  if (!q.contains("method") || !q["method"].is_string()) return false;
  for (const auto& [k, v] : q.items()) {
    if (k != "jsonrpc" && k != "method" && k != "params") return false;
  }
  return !q.contains("params") || q["params"].is_object();
}

void check_line(const JsonRpcDispatcher& d, std::string_view line, RpcSession& session) {
  std::optional<std::string> out;
  try {
    out = d.handle_line(line, session);
  } catch (...) {
    cellbench::fuzz::fail(__FILE__, __LINE__, "handle_line threw");
  }
  json req(json::value_t::discarded);
  bool too_deep = false;
  if (line.find('\0') == std::string_view::npos) {
    req = json::parse(
        line.begin(), line.end(),
        [&too_deep](int depth, json::parse_event_t event, const json&) {
          const bool open = event == json::parse_event_t::object_start ||
                            event == json::parse_event_t::array_start;
          if (open && depth >= JsonRpcDispatcher::kMaxDepth) too_deep = true;
          return !(open && too_deep);
        },
        false);
  }
  if (!out) {
    // Silence only for notifications: one, or a batch of only notifications.
    FUZZ_CHECK(!req.is_discarded());
    if (req.is_array()) {
      FUZZ_CHECK(!req.empty());
      for (const auto& q : req) FUZZ_CHECK(valid_notification(q));
    } else {
      FUZZ_CHECK(valid_notification(req));
    }
    return;
  }
  const json resp = json::parse(*out, nullptr, false);
  FUZZ_CHECK(!resp.is_discarded());
  if (req.is_discarded()) {
    check_response(resp);
    FUZZ_CHECK(resp["id"].is_null() && resp.contains("error"));
    // -32700 for text that is not JSON; a number too large to hold is reported the same way.
    FUZZ_CHECK(resp["error"]["code"] == rpc_code::kParseError);
    return;
  }
  if (too_deep) {
    check_response(resp);
    FUZZ_CHECK(resp["id"].is_null() && resp["error"]["code"] == rpc_code::kParseError);
    return;
  }
  if (req.is_array() && !req.empty()) {
    FUZZ_CHECK(resp.is_array() && !resp.empty() && resp.size() <= req.size());
    std::multiset<std::string> ids;
    for (const auto& r : resp) {
      check_response(r);
      ids.insert(r["id"].dump());
    }
    for (const auto& q : req) {
      if (q.is_object() && q.contains("id") && valid_id(q["id"])) {
        const auto it = ids.find(q["id"].dump());
        FUZZ_CHECK(it != ids.end());
        ids.erase(it);
      }
    }
    return;
  }
  check_response(resp);
  if (req.is_object() && req.contains("id") && valid_id(req["id"])) {
    FUZZ_CHECK(resp["id"] == req["id"]);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const MethodRegistry registry = make_registry();
  const JsonRpcDispatcher dispatcher(registry);
  cellbench::fuzz::ByteReader in(data, size);
  const std::uint8_t control = in.byte();
  FakeSession session((control & 0x01U) != 0);
  cellbench::daemon::LineFramer framer((control & 0x02U) != 0 ? 64 : 1U << 20U);
  framer.feed(
      in.rest(), [&](std::string_view line) { check_line(dispatcher, line, session); },
      [&] {
        const std::string e =
            JsonRpcDispatcher::error_line(rpc_code::kInvalidRequest, "Invalid Request: too long");
        check_response(json::parse(e));
      });
  return 0;
}
