// NTRIP client: connects to a caster through hal::TcpConnector, sends the
// request, checks the reply and hands the stream data to a PayloadSink (an
// RTCM 3 framer, a file), uploading the rover's GGA at an interval for
// virtual-reference-station mountpoints.
//
// Reconnection: a refused or dropped connection, a reply the parser rejects or
// a stream silent for idle_timeout_ns is retried after a back-off that starts
// at backoff_initial_ns and doubles up to backoff_max_ns; it returns to the
// initial value once a connection delivered data. Refusals that a retry cannot
// mend end run(): wrong credentials (HTTP 401 -> Errc::kPermission) and an
// unknown mountpoint (source table or 404 -> Errc::kNotFound, naming the
// mountpoints the caster offers). Every reconnect and its reason is counted
// and logged.
//
// Threads: run() blocks in the calling thread (the one that owns the sink);
// stop() and set_gga() may be called from any other. Waits are on the socket
// or a condition variable, never a polling loop. Streaming allocates nothing
// per read: one receive buffer is allocated at construction.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/hal/tcp.hpp"
#include "gici/ntrip/protocol.hpp"

namespace gici::ntrip {

struct ClientConfig {
  Request request;
  std::int64_t connect_timeout_ns = 10'000'000'000;
  std::int64_t idle_timeout_ns = 30'000'000'000;  // no byte for this long: reconnect
  std::int64_t gga_interval_ns = 0;               // 0: GGA only with the request (when set)
  std::int64_t backoff_initial_ns = 1'000'000'000;
  std::int64_t backoff_max_ns = 60'000'000'000;
  std::uint32_t max_failed_attempts = 0;  // consecutive; 0: retry for ever
  std::size_t receive_buffer_bytes = 4096;
};

// Checks ranges; errors name the field.
[[nodiscard]] Status validate(const ClientConfig& config);

struct ClientStats {
  std::uint64_t connect_attempts = 0;
  std::uint64_t connections = 0;       // attempts that got a stream reply
  std::uint64_t connect_failures = 0;  // no TCP connection
  std::uint64_t reply_failures = 0;    // connected, but no stream (bad reply, parse error)
  std::uint64_t drops = 0;             // a streaming connection ended (peer closed, error)
  std::uint64_t idle_timeouts = 0;     // a stream went silent for idle_timeout_ns
  std::uint64_t gga_sent = 0;
  std::uint64_t bytes_received = 0;
  std::uint64_t payload_bytes = 0;
  std::uint64_t backoff_ns_total = 0;
};

class Client {
 public:
  static constexpr std::size_t kMaxGgaBytes = 127;

  // The connector and sink must outlive the client. Check validate(config) first.
  Client(hal::TcpConnector& connector, ClientConfig config, PayloadSink& sink);

  // Runs until stop() (returns success), a permanent refusal or
  // max_failed_attempts consecutive failures (returns the last error).
  Status run();

  // Ends run() soon: wakes a blocked read or back-off. Any thread.
  void stop() noexcept;

  // The GGA sentence uploaded from now on (cut at kMaxGgaBytes; empty: none). Any thread.
  void set_gga(std::string_view sentence) noexcept;

  [[nodiscard]] ClientStats stats() const;
  // The reason of the last failure ("" when none), for status displays.
  [[nodiscard]] std::string last_error() const;

 private:
  // One connection from connect to its end. Ok result: stop was requested.
  Status session(bool& delivered_data);
  Status upload_gga(hal::TcpStream& stream);
  void record_failure(const Error& error);
  [[nodiscard]] bool stopping() const noexcept { return stop_.load(std::memory_order_acquire); }

  class CountingSink;

  hal::TcpConnector& connector_;
  const ClientConfig config_;
  PayloadSink& sink_;
  std::vector<std::uint8_t> buffer_;
  ResponseParser parser_;

  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable wake_;
  hal::TcpStream* current_ = nullptr;
  std::array<char, kMaxGgaBytes> gga_{};
  std::size_t gga_length_ = 0;
  ClientStats stats_;
  std::string last_error_;
};

}  // namespace gici::ntrip
