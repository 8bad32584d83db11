// JsonRpcDispatcher on request lines, without sockets: the nesting limit found by fuzzing.
#include "cellbench/daemon/json_rpc_dispatcher.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cellbench/daemon/method_registry.hpp"
#include "cellbench/daemon/rpc_error.hpp"

namespace {

using cellbench::daemon::JsonRpcDispatcher;
using cellbench::daemon::MethodRegistry;
using cellbench::daemon::RpcSession;
using nlohmann::json;

class Session : public RpcSession {
 public:
  [[nodiscard]] std::uint64_t id() const override { return 1; }
  [[nodiscard]] std::string peer() const override { return "tcp 127.0.0.1:1"; }
  [[nodiscard]] bool authenticated() const override { return false; }
  void set_authenticated() override {}
  [[nodiscard]] const std::set<std::string>& topics() const override { return topics_; }
  void subscribe(const std::string&) override {}
  void unsubscribe(const std::string&) override {}

 private:
  std::set<std::string> topics_;
};

MethodRegistry registry() {
  MethodRegistry r;
  r.add(
      "echo", [](const json& params, RpcSession&) { return params; }, "echo", false);
  r.add(
      "ping", [](const json&, RpcSession&) { return json("pong"); }, "ping");
  return r;
}

std::string nested(const std::string& method, int levels) {
  // The request object is level 1, params level 2, the arrays below it the rest.
  return R"({"jsonrpc":"2.0","id":7,"method":")" + method + R"(","params":{"a":)" +
         std::string(static_cast<std::size_t>(levels - 2), '[') +
         std::string(static_cast<std::size_t>(levels - 2), ']') + "}}";
}

json answer(const std::string& line) {
  const MethodRegistry r = registry();
  Session s;
  const auto out = JsonRpcDispatcher(r).handle_line(line, s);
  EXPECT_TRUE(out.has_value());
  return out ? json::parse(*out) : json();
}

// Found while writing tests/fuzz/fuzz_json_rpc and reproduced with it: params are copied (and
// echoed results printed) recursively, so a request nested a few hundred thousand levels deep
// (well inside the 1 MiB line limit, and before any auth check) overflowed the io thread's stack.
TEST(JsonRpcDispatcher, RequestsNestedTooDeeplyAreRefused) {
  for (const char* method : {"ping", "echo"}) {
    const json r = answer(nested(method, 300000));  // 600 kB
    EXPECT_TRUE(r["id"].is_null()) << r;
    EXPECT_EQ(r["error"]["code"], cellbench::daemon::rpc_code::kParseError) << r;
    EXPECT_NE(r["error"]["message"].get<std::string>().find("nested deeper than 64"),
              std::string::npos);
  }
  const json batch = answer(std::string(400000, '[') + std::string(400000, ']'));
  EXPECT_EQ(batch["error"]["code"], cellbench::daemon::rpc_code::kParseError) << batch;
}

TEST(JsonRpcDispatcher, NestingUpToTheLimitIsServed) {
  const json ok = answer(nested("echo", JsonRpcDispatcher::kMaxDepth));
  EXPECT_EQ(ok["id"], 7) << ok;
  EXPECT_TRUE(ok.contains("result")) << ok;
  const json deep = answer(nested("echo", JsonRpcDispatcher::kMaxDepth + 1));
  EXPECT_EQ(deep["error"]["code"], cellbench::daemon::rpc_code::kParseError) << deep;
}

TEST(JsonRpcDispatcher, SyntaxErrorsInDeepTextAreReportedAsSuch) {
  const json r = answer(std::string(1000, '[') + "}");
  EXPECT_EQ(r["error"]["code"], cellbench::daemon::rpc_code::kParseError) << r;
  EXPECT_EQ(r["error"]["message"].get<std::string>().find("nested"), std::string::npos) << r;
}

}  // namespace
