#include "cellbench/daemon/service_watchdog.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>

#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/systemd_notifier.hpp"

namespace cellbench::daemon {

struct ServiceWatchdog::Impl {
  explicit Impl(boost::asio::io_context& io) : timer(io) {}
  boost::asio::steady_timer timer;
  std::vector<std::pair<std::string, std::function<std::string()>>> checks;
  std::string problem;  // io thread
  std::chrono::microseconds period{0};
};

ServiceWatchdog::ServiceWatchdog(Daemon& daemon, const SystemdNotifier& notifier)
    : daemon_(daemon), notifier_(notifier), impl_(std::make_unique<Impl>(daemon.io())) {
  impl_->period = notifier_.watchdog_timeout() / 2;
}

ServiceWatchdog::~ServiceWatchdog() = default;

void ServiceWatchdog::add_check(std::string name, std::function<std::string()> check) {
  impl_->checks.emplace_back(std::move(name), std::move(check));
}

void ServiceWatchdog::start() {
  if (impl_->period.count() <= 0 || !notifier_.active()) return;
  daemon_.logger()->info("systemd watchdog: pinging every {} ms from the io thread",
                         impl_->period.count() / 1000);
  boost::asio::post(daemon_.io(), [this] { tick(); });
}

void ServiceWatchdog::tick() {
  std::string problem;
  for (const auto& [name, check] : impl_->checks) {
    std::string p = check();
    if (!p.empty()) {
      problem = name + ": " + p;
      break;
    }
  }
  if (problem != impl_->problem) {
    if (!problem.empty()) {
      daemon_.logger()->error("systemd watchdog: not feeding it: {}", problem);
      notifier_.status("unhealthy: " + problem);
    } else {
      daemon_.logger()->info("systemd watchdog: healthy again");
      notifier_.status("running");
    }
    impl_->problem = problem;
  }
  if (problem.empty()) {
    notifier_.watchdog();
    ++pings_;
  }
  impl_->timer.expires_after(impl_->period);
  impl_->timer.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) tick();
  });
}

}  // namespace cellbench::daemon
