#include "cellbench/daemon/daemon.hpp"

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "cellbench/daemon/control_server.hpp"
#include "cellbench/daemon/method_registry.hpp"
#include "cellbench/daemon/rpc_error.hpp"
#include "cellbench/daemon/run_export.hpp"
#include "cellbench/daemon/run_manager.hpp"
#include "cellbench/daemon/storage.hpp"
#include "rpc_params.hpp"

namespace cellbench::daemon {
namespace {

namespace asio = boost::asio;
using nlohmann::json;

/// Topics a client may subscribe to (docs/api.md).
const std::vector<std::string> kTopics{"state", "progress", "samples", "metrics", "log"};

std::int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Forwards log records to the `log` topic once a target is set.
class TopicSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  using Target = std::function<void(const std::string& level, const std::string& message)>;
  void set_target(Target target) {
    std::lock_guard lock(mutex_);
    target_ = std::move(target);
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (!target_) return;
    const auto level = spdlog::level::to_string_view(msg.level);
    target_(std::string(level.data(), level.size()),
            std::string(msg.payload.data(), msg.payload.size()));
  }
  void flush_() override {}

 private:
  Target target_;
};

json optional_json(const std::optional<std::int64_t>& v) { return v ? json(*v) : json(nullptr); }

json run_summary(const RunRecord& r) {
  return json{{"id", r.id},
              {"kind", r.kind},
              {"state", r.state},
              {"created_at_us", r.created_at_us},
              {"updated_at_us", r.updated_at_us},
              {"ended_at_us", optional_json(r.ended_at_us)},
              {"note", r.note}};
}

json parse_or_text(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  return j.is_discarded() ? json(text) : j;
}

}  // namespace

class Daemon::Impl {
 public:
  Impl(Config config, DaemonOptions options)
      : config_(std::move(config)),
        options_(std::move(options)),
        started_at_(std::chrono::steady_clock::now()),
        work_(asio::make_work_guard(io_)) {
    if (!options_.logger) throw std::invalid_argument("Daemon: no logger");
    // The daemon's own logger: the caller's sinks plus the `log` topic, so the caller's logger is
    // never modified while other threads may use it.
    topic_sink_ = std::make_shared<TopicSink>();
    std::vector<spdlog::sink_ptr> sinks = options_.logger->sinks();
    sinks.push_back(topic_sink_);
    log_ = std::make_shared<spdlog::logger>(options_.logger->name(), sinks.begin(), sinks.end());
    log_->set_level(spdlog::level::from_str(config_.daemon.log.level));
    log_->flush_on(spdlog::level::warn);

    std::filesystem::create_directories(config_.daemon.state_dir);
    StorageOptions so;
    so.db_path = std::filesystem::path(config_.daemon.state_dir) / "cellbench.db";
    so.batch_interval = std::chrono::milliseconds(config_.daemon.sample_batch_interval_ms);
    so.queue_capacity = static_cast<std::size_t>(config_.daemon.sample_queue_capacity);
    so.max_db_bytes = static_cast<std::uint64_t>(config_.daemon.max_db_mb) << 20U;
    so.logger = log_;
    storage_ = std::make_unique<Storage>(std::move(so));
    for (const auto id : storage_->interrupted_runs()) {
      log_->warn("run {} was active when the daemon last stopped; marked interrupted", id);
    }
    json snapshot{{"source", config_.source}, {"config", json::parse(config_.effective_json)}};
    config_id_ = storage_->save_config_snapshot(config_.source, snapshot.dump());

    runs_ =
        std::make_unique<RunManager>(*storage_, [this](std::int64_t id, const RunTransition& t) {
          publish("state", json{{"run_id", id},
                                {"from", to_string(t.from)},
                                {"to", to_string(t.to)},
                                {"event", to_string(t.event)},
                                {"reason", t.reason}});
          log_->info("run {}: {} -> {} ({}{}{})", id, to_string(t.from), to_string(t.to),
                     to_string(t.event), t.reason.empty() ? "" : ": ", t.reason);
        });
    register_core_methods();
  }

  ~Impl() {
    request_stop();
    wait();
    topic_sink_->set_target({});
  }

  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void start() {
    if (thread_.joinable() || stop_requested_) return;
    ControlServerOptions co;
    co.unix_path = config_.daemon.socket_path;
    if (config_.daemon.tcp) {
      co.tcp_enabled = true;
      co.tcp_bind = config_.daemon.tcp->bind;
      co.tcp_port = config_.daemon.tcp->port;
    }
    co.max_queued_messages = static_cast<std::size_t>(config_.daemon.subscriber_queue_messages);
    co.max_clients = static_cast<std::size_t>(config_.daemon.max_clients);
    co.logger = log_;
    control_ = std::make_unique<ControlServer>(io_, methods_, co);
    topic_sink_->set_target([this](const std::string& level, const std::string& message) {
      control_->publish("log", json{{"level", level}, {"message", message}, {"t_us", wall_us()}});
    });
    if (options_.handle_signals) {
      signals_.emplace(io_, SIGINT, SIGTERM);
      signals_->async_wait([this](const boost::system::error_code& ec, int signo) {
        if (ec) return;
        log_->info("received {}, shutting down", signo == SIGTERM ? "SIGTERM" : "SIGINT");
        request_stop();
      });
    }
    log_->info("cellbenchd listening on {}{}", config_.daemon.socket_path,
               control_->tcp_port() != 0 ? " and 127.0.0.1:" + std::to_string(control_->tcp_port())
                                         : std::string());
    thread_ = std::thread([this] { io_thread(); });
  }

  void io_thread() {
    try {
      io_.run();
    } catch (const std::exception& e) {
      log_->critical("io thread ended by an exception: {}", e.what());
      shutdown_on_io_thread();
    }
  }

  void request_stop() {
    if (stop_requested_.exchange(true)) return;
    if (!thread_.joinable()) return;
    asio::post(io_, [this] { shutdown_on_io_thread(); });
  }

  void shutdown_on_io_thread() {
    for (const auto& f : stopping_hooks_) f();
    try {
      runs_->interrupt("the daemon was shut down");
    } catch (const std::exception& e) {
      log_->error("shutdown: cannot mark the active run interrupted: {}", e.what());
    }
    topic_sink_->set_target({});
    if (control_) control_->stop();
    if (signals_) {
      boost::system::error_code ignored;
      signals_->cancel(ignored);
    }
    work_.reset();
    io_.stop();
  }

  void wait() {
    if (thread_.joinable()) thread_.join();
  }

  void publish(const std::string& topic, const json& params) {
    if (control_) control_->publish(topic, params);
  }

  json status() const {
    json s;
    s["protocol_version"] = kControlProtocolVersion;
    s["version"] = "0.1.0";
    s["pid"] = static_cast<std::int64_t>(::getpid());
    s["uptime_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_at_).count();
    s["config"] = config_.source;
    s["state_dir"] = config_.daemon.state_dir;
    s["socket"] = config_.daemon.socket_path;
    s["tcp_port"] =
        control_ && control_->tcp_port() != 0 ? json(control_->tcp_port()) : json(nullptr);
    if (const auto r = runs_->current()) {
      s["run"] = json{{"id", r->id},
                      {"kind", r->kind},
                      {"state", to_string(r->state)},
                      {"paused_from", r->paused_from ? json(to_string(*r->paused_from)) : json()}};
    } else {
      s["run"] = nullptr;
    }
    const auto cs = control_->stats();
    s["control"] = json{{"clients", cs.clients},     {"accepted", cs.accepted},
                        {"refused", cs.refused},     {"requests", cs.requests},
                        {"oversized", cs.oversized}, {"dropped_slow", cs.dropped_slow}};
    const auto st = storage_->stats();
    s["storage"] =
        json{{"queued", st.queued},
             {"overflow", st.overflow},
             {"committed_batches", st.committed_batches},
             {"committed_samples", st.committed_samples},
             {"write_errors", st.write_errors},
             {"last_error", st.last_error},
             {"state", st.state},
             {"fault", storage_->fault().value_or("")},
             {"held", st.held},
             {"lost", st.lost},
             {"max_db_mb", st.max_db_bytes > 0 ? json(st.max_db_bytes >> 20U) : json(nullptr)}};
    s["interrupted_runs"] = storage_->interrupted_runs();
    for (const auto& [name, provider] : status_sections_) s[name] = provider();
    return s;
  }

  void register_core_methods() {
    methods_.add(
        "status",
        [this](const json& params, RpcSession&) {
          RpcParams p(params, {});
          return status();
        },
        "daemon, run, control and storage state");

    methods_.add(
        "auth",
        [this](const json& params, RpcSession& session) {
          RpcParams p(params, {"token"});
          const std::string token = *p.string("token", true);
          const std::string& expected = config_.daemon.tcp ? config_.daemon.tcp->token : "";
          if (session.authenticated()) return json{{"authenticated", true}};
          // Constant-time comparison: the token is a shared secret.
          unsigned diff = token.size() == expected.size() ? 0U : 1U;
          for (std::size_t i = 0; i < token.size() && i < expected.size(); ++i) {
            diff |= static_cast<unsigned>(token[i] ^ expected[i]);
          }
          if (expected.empty() || diff != 0) {
            log_->warn("control: {} sent a wrong token", session.peer());
            throw RpcError(rpc_code::kUnauthorized, "Unauthorized: wrong token");
          }
          session.set_authenticated();
          return json{{"authenticated", true}};
        },
        "authenticate a TCP connection {token}", false);

    methods_.add(
        "subscribe",
        [](const json& params, RpcSession& session) {
          RpcParams p(params, {"topics"});
          const auto topics = *p.strings("topics", true);
          for (const auto& t : topics) {
            if (std::find(kTopics.begin(), kTopics.end(), t) == kTopics.end()) {
              throw RpcParams::invalid("unknown topic '" + t +
                                       "' (topics: state, progress, samples, metrics, log)");
            }
          }
          for (const auto& t : topics) session.subscribe(t);
          return json{{"topics", session.topics()}};
        },
        "receive notifications {topics: [state, progress, samples, metrics, log]}");

    methods_.add(
        "unsubscribe",
        [](const json& params, RpcSession& session) {
          RpcParams p(params, {"topics"});
          const auto topics = *p.strings("topics", true);
          for (const auto& t : topics) session.unsubscribe(t);
          return json{{"topics", session.topics()}};
        },
        "stop notifications {topics}");

    methods_.add(
        "runs.list",
        [this](const json& params, RpcSession&) {
          RpcParams p(params, {"limit", "offset"});
          const auto limit = p.integer("limit", 1, 1000, false).value_or(50);
          const auto offset = p.integer("offset", 0, 1'000'000'000, false).value_or(0);
          json runs = json::array();
          for (const auto& r : storage_->list_runs(static_cast<std::size_t>(limit),
                                                   static_cast<std::size_t>(offset))) {
            runs.push_back(run_summary(r));
          }
          return json{{"runs", runs}};
        },
        "stored runs, newest first {limit?, offset?}");

    methods_.add(
        "runs.get",
        [this](const json& params, RpcSession&) {
          RpcParams p(params, {"id"});
          const auto id = *p.integer("id", 1, INT64_MAX, true);
          const auto run = storage_->get_run(id);
          if (!run) throw RpcError(rpc_code::kNotFound, "no run " + std::to_string(id));
          json out = run_summary(*run);
          out["params"] = parse_or_text(run->params_json);
          out["config_id"] = optional_json(run->config_id);
          json transitions = json::array();
          for (const auto& t : storage_->run_transitions(id)) {
            transitions.push_back(json{{"t_us", t.t_us},
                                       {"from", t.from},
                                       {"to", t.to},
                                       {"event", t.event},
                                       {"note", t.note}});
          }
          out["transitions"] = transitions;
          out["calibration"] = nullptr;
          if (run->calibration_id) {
            if (const auto c = storage_->get_calibration(*run->calibration_id)) {
              out["calibration"] = json{{"id", c->id},
                                        {"kind", c->kind},
                                        {"created_at_us", c->created_at_us},
                                        {"result", parse_or_text(c->result_json)}};
            }
          }
          json results = json::object();
          for (const auto& r : storage_->results(id)) results[r.name] = parse_or_text(r.value_json);
          out["results"] = results;
          out["samples"] = json{{"robot", storage_->count_robot_samples(id)},
                                {"tracker", storage_->count_tracker_samples(id)},
                                {"attained_poses", storage_->count_attained_poses(id)}};
          return out;
        },
        "one run with its history, calibration, results and sample counts {id}");

    methods_.add(
        "runs.export",
        [this](const json& params, RpcSession& session) {
          RpcParams p(params, {"id", "dir"});
          const auto id = *p.integer("id", 1, INT64_MAX, true);
          const std::string dir = *p.string("dir", true, 4096);
          // Samples still queued for an active run are written first, so the files hold them.
          storage_->flush();
          try {
            const auto r = export_run(*storage_, id, dir);
            json files = json::array();
            for (const auto& f : r.files) files.push_back(json{{"name", f.name}, {"rows", f.rows}});
            log_->info("run {} exported to {} for {}", id, r.dir.string(), session.peer());
            return json{{"dir", r.dir.string()}, {"files", files}};
          } catch (const RunExportError& e) {
            switch (e.kind()) {
              case RunExportError::Kind::kNoSuchRun:
                throw RpcError(rpc_code::kNotFound, e.what());
              case RunExportError::Kind::kRelativeDir:
                throw RpcParams::invalid(e.what());
              case RunExportError::Kind::kIo:
                break;
            }
            log_->warn("run {}: {}", id, e.what());
            throw RpcError(rpc_code::kExportFailed, e.what());
          } catch (const StorageError& e) {
            throw RpcError(rpc_code::kInternalError, e.what());
          }
        },
        "write a run's pose data, samples, results and calibration as files {id, dir}");

    const auto control = [this](RunEvent event) {
      return [this, event](const json& params, RpcSession& session) {
        RpcParams p(params, {"id", "reason"});
        const auto id = p.integer("id", 1, INT64_MAX, false);
        const std::string reason = p.string("reason", false).value_or("");
        const auto current = runs_->current();
        if (!runs_->active() || !current)
          throw RpcError(rpc_code::kNoActiveRun, "no run is active");
        if (id && *id != current->id) {
          throw RpcError(rpc_code::kNoActiveRun, "run " + std::to_string(*id) +
                                                     " is not the active run (" +
                                                     std::to_string(current->id) + ")");
        }
        const std::string note = reason.empty() ? "requested by " + session.peer()
                                                : reason + " (" + session.peer() + ")";
        const RunTransition t = runs_->apply(event, note);
        if (!t.accepted) throw RpcError(rpc_code::kInvalidTransition, t.reason);
        return json{{"id", current->id}, {"from", to_string(t.from)}, {"state", to_string(t.to)}};
      };
    };
    methods_.add("run.pause", control(RunEvent::kPause), "hold the active run {id?, reason?}");
    methods_.add("run.resume", control(RunEvent::kResume), "continue a paused run {id?, reason?}");
    methods_.add("run.abort", control(RunEvent::kAbort), "stop the active run {id?, reason?}");
  }

  Config config_;
  DaemonOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  std::chrono::steady_clock::time_point started_at_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> work_;
  std::optional<asio::signal_set> signals_;
  std::shared_ptr<TopicSink> topic_sink_;
  MethodRegistry methods_;
  std::unique_ptr<Storage> storage_;
  std::int64_t config_id_ = 0;
  std::unique_ptr<RunManager> runs_;
  std::unique_ptr<ControlServer> control_;
  std::map<std::string, std::function<json()>> status_sections_;
  std::vector<std::function<void()>> stopping_hooks_;
  std::atomic<bool> stop_requested_{false};
  std::thread thread_;
};

Daemon::Daemon(Config config, DaemonOptions options)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(options))) {}
Daemon::~Daemon() = default;

void Daemon::start() { impl_->start(); }
void Daemon::request_stop() { impl_->request_stop(); }
void Daemon::wait() { impl_->wait(); }
const Config& Daemon::config() const { return impl_->config_; }
std::int64_t Daemon::config_snapshot_id() const { return impl_->config_id_; }
MethodRegistry& Daemon::methods() { return impl_->methods_; }
RunManager& Daemon::runs() { return *impl_->runs_; }
Storage& Daemon::storage() { return *impl_->storage_; }
ControlServer& Daemon::control() {
  if (!impl_->control_) throw std::logic_error("Daemon::control() before start()");
  return *impl_->control_;
}
boost::asio::io_context& Daemon::io() { return impl_->io_; }
std::shared_ptr<spdlog::logger> Daemon::logger() const { return impl_->log_; }
void Daemon::post(std::function<void()> f) { boost::asio::post(impl_->io_, std::move(f)); }
void Daemon::publish(const std::string& topic, const nlohmann::json& params) {
  impl_->publish(topic, params);
}
void Daemon::add_status_section(const std::string& name, std::function<nlohmann::json()> provider) {
  impl_->status_sections_[name] = std::move(provider);
}
void Daemon::on_stopping(std::function<void()> f) {
  impl_->stopping_hooks_.push_back(std::move(f));
}

}  // namespace cellbench::daemon
