#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "cellbench/tracker/link_stats.hpp"
#include "cellbench/tracker/sample_queue.hpp"
#include "cellbench/tracker/transport.hpp"

namespace cellbench::tracker {

struct LineStreamLinkConfig {
  double frame_period_s = 0.01;  ///< period of the stream's frame counter
  std::size_t offset_window = 256;
  std::chrono::milliseconds open_timeout{2000};
  std::chrono::milliseconds idle_timeout{2000};  ///< no byte for this long: the link is dead
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{5000};
  std::size_t max_line_bytes = 4096;
  std::size_t queue_capacity = 4096;
};

/// Ingest for trackers that stream one JSON or CSV line per sample (LineStreamParser) over TCP
/// or serial. Same guarantees as NdiLink: bad lines are counted (garbage) and skipped, duplicate
/// or older frame numbers of a handle are dropped, the link reconnects with capped back-off,
/// samples (one tool each) go into a bounded queue.
class LineStreamLink {
 public:
  using TransportFactory = std::function<std::unique_ptr<Transport>()>;

  LineStreamLink(TransportFactory factory, LineStreamLinkConfig config);
  LineStreamLink(const LineStreamLink&) = delete;
  LineStreamLink& operator=(const LineStreamLink&) = delete;
  LineStreamLink(LineStreamLink&&) = delete;
  LineStreamLink& operator=(LineStreamLink&&) = delete;
  ~LineStreamLink();

  void start();
  void stop();
  [[nodiscard]] SampleQueue& samples();
  [[nodiscard]] LinkStats stats() const;
  [[nodiscard]] std::string last_error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::tracker
