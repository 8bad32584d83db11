#include "cellbench/interlocks/cell_interlocks.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "cellbench/daemon/config.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/method_registry.hpp"
#include "cellbench/daemon/rpc_error.hpp"
#include "cellbench/modbus/interlock_monitor.hpp"
#include "cellbench/modbus/modbus_client.hpp"
#include "cellbench/sim_plc/sim_plc.hpp"

namespace cellbench::interlocks {
namespace {

using nlohmann::json;

struct NamedInput {
  const char* name;
  const daemon::PlcInputConfig* config;
};

std::vector<NamedInput> inputs_of(const daemon::PlcConfig& p) {
  std::vector<NamedInput> out;
  for (const NamedInput in :
       {NamedInput{"door_closed", &p.door_closed}, NamedInput{"estop_healthy", &p.estop_healthy},
        NamedInput{"robot_ready", &p.robot_ready}}) {
    if (in.config->enabled) out.push_back(in);
  }
  return out;
}

modbus::BitTable table_of(const daemon::PlcInputConfig& in) {
  return in.table == "coil" ? modbus::BitTable::kCoil : modbus::BitTable::kDiscreteInput;
}

daemon::RpcError invalid(const std::string& message) {
  return daemon::RpcError(daemon::rpc_code::kInvalidParams, "Invalid params: " + message);
}

void only_keys(const json& params, std::initializer_list<std::string_view> allowed) {
  if (!params.is_object()) throw invalid("params must be an object");
  for (const auto& [key, value] : params.items()) {
    bool ok = false;
    for (const auto a : allowed) ok = ok || key == a;
    if (!ok) throw invalid("unknown parameter '" + key + "'");
  }
}

bool required_bool(const json& params, const char* key) {
  const auto it = params.find(key);
  if (it == params.end()) throw invalid(std::string("'") + key + "' is required");
  if (!it->is_boolean()) throw invalid(std::string("'") + key + "' must be true or false");
  return it->get<bool>();
}

}  // namespace

struct CellInterlocks::Impl {
  std::optional<daemon::PlcConfig> plc;
  bool simulated = false;
  std::shared_ptr<spdlog::logger> log;
  std::vector<std::function<void(std::string)>> open_cbs;
  std::vector<std::function<void()>> close_cbs;
  std::unique_ptr<sim_plc::SimPlc> sim;
  mutable std::mutex mutex;  // guards monitor (created by start(), read by status())
  std::unique_ptr<modbus::InterlockMonitor> monitor;
  std::uint64_t openings = 0;  // poller thread writes, under mutex

  /// The bit an input reads when closed/open, written into the simulated PLC.
  void set_sim_input(const daemon::PlcInputConfig& in, bool closed) const {
    const bool bit = closed != in.active_low;
    if (in.table == "coil")
      sim->set_coil(in.address, bit);
    else
      sim->set_discrete_input(in.address, bit);
  }
  [[nodiscard]] bool sim_input_closed(const daemon::PlcInputConfig& in) const {
    const bool bit = in.table == "coil" ? sim->coil(in.address) : sim->discrete_input(in.address);
    return bit != in.active_low;
  }
};

CellInterlocks::CellInterlocks(daemon::Daemon& daemon)
    : daemon_(daemon), impl_(std::make_unique<Impl>()) {
  const auto& config = daemon_.config();
  impl_->plc = config.plc;
  impl_->simulated = config.plc && config.sim.plc.enabled;
  impl_->log = daemon_.logger();
  if (impl_->simulated) {
    sim_plc::SimPlcConfig sc;
    sc.bind = config.plc->host == "localhost" ? "127.0.0.1" : config.plc->host;
    sc.port = config.plc->port;
    sc.closed_inputs.clear();
    impl_->sim = std::make_unique<sim_plc::SimPlc>(sc);
    for (const auto& in : inputs_of(*impl_->plc)) impl_->set_sim_input(*in.config, true);
    register_sim_methods();
  }
  daemon_.add_status_section("plc", [this] { return status(); });
}

CellInterlocks::~CellInterlocks() { stop(); }

void CellInterlocks::on_open(std::function<void(std::string reason)> cb) {
  impl_->open_cbs.push_back(std::move(cb));
}
void CellInterlocks::on_close(std::function<void()> cb) {
  impl_->close_cbs.push_back(std::move(cb));
}

bool CellInterlocks::enabled() const { return impl_->plc.has_value(); }

void CellInterlocks::start() {
  if (!impl_->plc) {
    impl_->log->info("plc: no plc section in the configuration; interlocks are not monitored");
    return;
  }
  std::lock_guard lock(impl_->mutex);
  if (impl_->monitor) return;
  const auto& p = *impl_->plc;
  modbus::ModbusLinkConfig link;
  link.kind = p.transport == "rtu" ? modbus::ModbusLinkConfig::Kind::kRtu
                                   : modbus::ModbusLinkConfig::Kind::kTcp;
  link.host = p.host;
  link.port = p.port;
  link.device = p.device;
  link.baud = p.baud;
  link.parity = p.parity.empty() ? 'E' : p.parity[0];
  link.data_bits = p.data_bits;
  link.stop_bits = p.stop_bits;
  link.unit_id = p.unit_id;
  link.response_timeout_ms = p.timeout_ms;
  if (impl_->sim) {
    impl_->sim->start();
    link.host = "127.0.0.1";
    link.port = impl_->sim->port();
    impl_->log->info("plc: simulated PLC listening on 127.0.0.1:{}", link.port);
  }
  modbus::InterlockMonitorConfig mc;
  for (const auto& in : inputs_of(p)) {
    mc.inputs.push_back(
        {in.name, table_of(*in.config), in.config->address, !in.config->active_low});
  }
  if (p.test_running.enabled) mc.outputs.test_running = p.test_running.address;
  if (p.alarm.enabled) mc.outputs.alarm = p.alarm.address;
  mc.poll_period = std::chrono::milliseconds(p.poll_ms);
  mc.reconnect_min = std::chrono::milliseconds(p.reconnect_min_ms);
  mc.reconnect_max = std::chrono::milliseconds(p.reconnect_max_ms);
  auto monitor = std::make_unique<modbus::InterlockMonitor>(
      std::make_unique<modbus::ModbusClient>(link), std::move(mc));
  monitor->on_open([this](const modbus::InterlockEvent& e) { handle(e); });
  monitor->on_close([this](const modbus::InterlockEvent& e) { handle(e); });
  impl_->log->info("plc: polling {} every {} ms (interlocks open until the first good poll)",
                   monitor->status().link, p.poll_ms);
  monitor->start();
  impl_->monitor = std::move(monitor);
}

void CellInterlocks::stop() {
  std::unique_ptr<modbus::InterlockMonitor> monitor;
  {
    std::lock_guard lock(impl_->mutex);
    monitor = std::move(impl_->monitor);
  }
  if (monitor) monitor->stop();  // joins the poller: no callback runs after this
  if (impl_->sim) impl_->sim->stop();
}

void CellInterlocks::handle(const modbus::InterlockEvent& e) {
  const bool opened = e.kind == modbus::InterlockEvent::Kind::kOpened;
  if (opened) {
    {
      std::lock_guard lock(impl_->mutex);
      ++impl_->openings;
    }
    impl_->log->warn("plc: interlock open: {} (poll {})", e.reason, e.poll);
  } else {
    impl_->log->info("plc: interlocks closed (poll {})", e.poll);
  }
  daemon_.publish("metrics", json{{"run_id", nullptr},
                                  {"name", "interlock"},
                                  {"value", json{{"closed", !opened},
                                                 {"reason", e.reason},
                                                 {"link_down", e.link_down},
                                                 {"open_inputs", e.open_inputs}}}});
  if (opened) {
    for (const auto& cb : impl_->open_cbs) cb(e.reason);
  } else {
    for (const auto& cb : impl_->close_cbs) cb();
  }
}

bool CellInterlocks::all_closed() const {
  if (!impl_->plc) return true;
  std::lock_guard lock(impl_->mutex);
  return impl_->monitor && impl_->monitor->all_closed();
}

std::string CellInterlocks::open_reason() const {
  if (!impl_->plc) return "";
  std::lock_guard lock(impl_->mutex);
  if (!impl_->monitor) return "PLC not started";
  return impl_->monitor->status().open_reason;
}

void CellInterlocks::set_run_state(bool running, bool alarm) {
  std::lock_guard lock(impl_->mutex);
  if (impl_->monitor) impl_->monitor->set_outputs(running, alarm);
}

sim_plc::SimPlc* CellInterlocks::sim() { return impl_->sim.get(); }

json CellInterlocks::status() const {
  if (!impl_->plc) return json{{"enabled", false}, {"all_closed", true}};
  std::lock_guard lock(impl_->mutex);
  json s{
      {"enabled", true}, {"simulated", impl_->simulated}, {"started", impl_->monitor != nullptr}};
  if (!impl_->monitor) {
    s["all_closed"] = false;
    s["open_reason"] = "PLC not started";
    return s;
  }
  const auto st = impl_->monitor->status();
  s["link"] = st.link;
  s["connected"] = st.connected;
  s["all_closed"] = st.all_closed;
  s["open_reason"] = st.open_reason;
  json inputs = json::object();
  for (const auto& [name, closed] : st.inputs) inputs[name] = closed ? json(*closed) : json();
  s["inputs"] = inputs;
  s["outputs"] =
      json{{"test_running", st.test_running}, {"alarm", st.alarm}, {"written", st.outputs_written}};
  s["polls"] = st.polls;
  s["poll_errors"] = st.poll_errors;
  s["connects"] = st.connects;
  s["connect_failures"] = st.connect_failures;
  s["openings"] = impl_->openings;
  s["last_error"] = st.last_error;
  return s;
}

void CellInterlocks::register_sim_methods() {
  auto& methods = daemon_.methods();
  methods.add(
      "sim.plc.set",
      [this](const json& params, daemon::RpcSession&) {
        only_keys(params, {"input", "closed"});
        const auto it = params.find("input");
        if (it == params.end() || !it->is_string()) throw invalid("'input' must be a string");
        const bool closed = required_bool(params, "closed");
        const std::string name = it->get<std::string>();
        for (const auto& in : inputs_of(*impl_->plc)) {
          if (name == in.name) {
            impl_->set_sim_input(*in.config, closed);
            return json{{"input", name}, {"closed", closed}};
          }
        }
        throw invalid("unknown or disabled input '" + name +
                      "' (door_closed, estop_healthy, robot_ready)");
      },
      "simulated PLC: open or close an interlock input {input, closed}");
  methods.add(
      "sim.plc.freeze",
      [this](const json& params, daemon::RpcSession&) {
        only_keys(params, {"frozen"});
        const bool frozen = required_bool(params, "frozen");
        impl_->sim->set_frozen(frozen);
        return json{{"frozen", frozen}};
      },
      "simulated PLC: stop (true) or resume (false) answering requests {frozen}");
  methods.add(
      "sim.plc.get",
      [this](const json& params, daemon::RpcSession&) {
        only_keys(params, {});
        json inputs = json::object();
        for (const auto& in : inputs_of(*impl_->plc)) {
          inputs[in.name] = impl_->sim_input_closed(*in.config);
        }
        json outputs = json::object();
        const auto& p = *impl_->plc;
        if (p.test_running.enabled)
          outputs["test_running"] = impl_->sim->coil(p.test_running.address);
        if (p.alarm.enabled) outputs["alarm"] = impl_->sim->coil(p.alarm.address);
        return json{{"inputs", inputs}, {"outputs", outputs}, {"port", impl_->sim->port()}};
      },
      "simulated PLC: its inputs and the outputs cellbench wrote {}");
}

}  // namespace cellbench::interlocks
