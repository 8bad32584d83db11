#include "cellbench/daemon/json_rpc_dispatcher.hpp"

#include <exception>
#include <nlohmann/json.hpp>

#include "cellbench/daemon/rpc_error.hpp"

namespace cellbench::daemon {
namespace {

using nlohmann::json;

json error_object(const json& id, int code, const std::string& message) {
  return json{{"jsonrpc", "2.0"}, {"error", {{"code", code}, {"message", message}}}, {"id", id}};
}

/// One request object -> its response, or null for a notification.
json handle_one(const json& req, const MethodRegistry& registry, RpcSession& session) {
  if (!req.is_object())
    return error_object(nullptr, rpc_code::kInvalidRequest, "Invalid Request: expected an object");
  json id = nullptr;
  bool has_id = false;
  if (const auto it = req.find("id"); it != req.end()) {
    if (!(it->is_string() || it->is_number() || it->is_null())) {
      return error_object(nullptr, rpc_code::kInvalidRequest,
                          "Invalid Request: id must be a string, a number or null");
    }
    id = *it;
    has_id = true;
  }
  const auto invalid = [&](const std::string& why) {
    return error_object(id, rpc_code::kInvalidRequest, "Invalid Request: " + why);
  };
  const auto v = req.find("jsonrpc");
  if (v == req.end() || !v->is_string() || v->get<std::string>() != "2.0") {
    return invalid("\"jsonrpc\" must be \"2.0\"");
  }
  const auto m = req.find("method");
  if (m == req.end() || !m->is_string()) return invalid("\"method\" must be a string");
  for (const auto& [key, value] : req.items()) {
    if (key != "jsonrpc" && key != "method" && key != "params" && key != "id") {
      return invalid("unknown member \"" + key + "\"");
    }
  }
  json params = json::object();
  if (const auto p = req.find("params"); p != req.end()) {
    if (!p->is_object()) {
      return error_object(id, rpc_code::kInvalidParams,
                          "Invalid params: params must be an object (named parameters)");
    }
    params = *p;
  }
  const std::string method = m->get<std::string>();
  json response;
  const MethodRegistry::Entry* entry = registry.find(method);
  if (entry == nullptr) {
    response = error_object(id, rpc_code::kMethodNotFound, "Method not found: " + method);
  } else if (entry->requires_auth && !session.authenticated()) {
    response =
        error_object(id, rpc_code::kUnauthorized, "Unauthorized: send auth {\"token\": ...} first");
  } else {
    try {
      json result = entry->handler(params, session);
      response = json{{"jsonrpc", "2.0"}, {"result", std::move(result)}, {"id", id}};
    } catch (const RpcError& e) {
      response = error_object(id, e.code(), e.what());
    } catch (const std::exception& e) {
      response =
          error_object(id, rpc_code::kInternalError, std::string("Internal error: ") + e.what());
    }
  }
  return has_id ? response : json();
}

}  // namespace

std::string JsonRpcDispatcher::error_line(int code, const std::string& message) {
  // A parse error's message quotes the bytes it stopped at, which may be invalid UTF-8.
  return error_object(nullptr, code, message).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::optional<std::string> JsonRpcDispatcher::handle_line(std::string_view line,
                                                          RpcSession& session) const {
  try {
    json req;
    // JSON text never holds a raw NUL; the parser would take one for the end of the input and
    // accept whatever came before it.
    if (const auto nul = line.find('\0'); nul != std::string_view::npos) {
      return error_line(rpc_code::kParseError,
                        "Parse error: NUL byte at offset " + std::to_string(nul));
    }
    bool too_deep = false;
    try {
      // Containers below kMaxDepth are dropped as they are parsed (the parse itself does not
      // recurse), so a syntax error further on is still reported as one.
      req = json::parse(line.begin(), line.end(),
                        [&too_deep](int depth, json::parse_event_t event, const json&) {
                          if ((event == json::parse_event_t::object_start ||
                               event == json::parse_event_t::array_start) &&
                              depth >= kMaxDepth) {
                            too_deep = true;
                            return false;
                          }
                          return true;
                        });
    } catch (const json::exception& e) {  // parse_error, or out_of_range for a number overflow
      return error_line(rpc_code::kParseError, std::string("Parse error: ") + e.what());
    }
    if (too_deep) {
      return error_line(rpc_code::kParseError,
                        "Parse error: nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    if (req.is_array()) {
      if (req.empty()) return error_line(rpc_code::kInvalidRequest, "Invalid Request: empty batch");
      json out = json::array();
      for (const auto& r : req) {
        json resp = handle_one(r, registry_, session);
        if (!resp.is_null()) out.push_back(std::move(resp));
      }
      if (out.empty()) return std::nullopt;
      return out.dump(-1, ' ', false, json::error_handler_t::replace);
    }
    json resp = handle_one(req, registry_, session);
    if (resp.is_null()) return std::nullopt;
    // Results may hold text from storage; replace invalid UTF-8 rather than fail the dump.
    return resp.dump(-1, ' ', false, json::error_handler_t::replace);
  } catch (const std::exception& e) {
    return error_line(rpc_code::kInternalError, std::string("Internal error: ") + e.what());
  }
}

}  // namespace cellbench::daemon
