// The NTRIP client against a small caster started on loopback by the test,
// streaming the real RTCM 3 capture GMSD7_20121014.rtcm3 (1143 CRC-valid
// frames) in NTRIP 1 (ICY) and NTRIP 2 (chunked) form, through the Linux TCP
// backend.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/hal/linux/tcp_socket.hpp"
#include "gici/ntrip/client.hpp"
#include "gici/ntrip/protocol.hpp"
#include "gici/rtcm3/framer.hpp"

namespace gici::ntrip {
namespace {

using namespace std::chrono_literals;

const std::filesystem::path kCapture =
    std::filesystem::path(GICI_SHARED_DATA_DIR) / "streams" / "GMSD7_20121014.rtcm3";

std::string read_capture() {
  std::ifstream in(kCapture, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool send_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::send(fd, data.data(), data.size(), MSG_NOSIGNAL);
    if (n <= 0)
      return false;
    data.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

// One accepted connection as the caster sees it.
struct CasterConnection {
  int fd = -1;
  std::string request;  // up to and including the blank line
  // Reads what the client sent since (GGA lines), waiting at most `wait`.
  std::string receive(std::chrono::milliseconds wait) const {
    std::string got;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(wait.count())) == 1 && (p.revents & POLLIN) != 0) {
      char buf[512];
      const ssize_t n = ::recv(fd, buf, sizeof(buf), MSG_DONTWAIT);
      if (n > 0)
        got.assign(buf, static_cast<std::size_t>(n));
    }
    return got;
  }
};

// Accepts connections one after the other on 127.0.0.1 and lets the test's
// handler answer each (index counts from 0). The handler returns; the caster
// closes the connection.
class LoopbackCaster {
 public:
  using Handler = std::function<void(CasterConnection&, int index)>;

  explicit LoopbackCaster(Handler handler) : handler_(std::move(handler)) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
        ::listen(listen_fd_, 4) != 0) {
      ADD_FAILURE() << "loopback caster: bind/listen failed: " << std::strerror(errno);
      return;
    }
    socklen_t len = sizeof(addr);
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~LoopbackCaster() {
    stop_ = true;
    ::shutdown(listen_fd_, SHUT_RDWR);
    if (thread_.joinable())
      thread_.join();
    ::close(listen_fd_);
  }
  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] int connections() const { return accepted_.load(); }
  [[nodiscard]] std::vector<std::string> requests() const {
    std::lock_guard lock(mutex_);
    return requests_;
  }

 private:
  void serve() {
    while (!stop_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) != 1)
        continue;
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0)
        continue;
      CasterConnection c{fd, {}};
      char ch = 0;
      while (c.request.find("\r\n\r\n") == std::string::npos && ::recv(fd, &ch, 1, 0) == 1)
        c.request.push_back(ch);
      {
        std::lock_guard lock(mutex_);
        requests_.push_back(c.request);
      }
      const int index = accepted_.fetch_add(1);
      handler_(c, index);
      ::close(fd);
    }
  }

  Handler handler_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> accepted_{0};
  mutable std::mutex mutex_;
  std::vector<std::string> requests_;
};

// Frames what the client delivers, as the firmware would.
class FramingSink final : public PayloadSink, public rtcm3::FrameSink {
 public:
  void on_payload(std::span<const std::uint8_t> bytes) override {
    if (bytes_ >= 20'000 && !marked_) {
      mark_.reset();
      marked_ = true;
    }
    framer_.feed(bytes, *this);
    bytes_ += bytes.size();
    if (marked_)
      steady_allocations_ = mark_.thread_allocations();
    delivered_.store(bytes_);
  }
  void on_frame(const rtcm3::Frame&) override {}
  [[nodiscard]] std::uint64_t delivered() const { return delivered_.load(); }
  [[nodiscard]] const rtcm3::FramerStats& stats() const { return framer_.stats(); }
  [[nodiscard]] std::uint64_t steady_allocations() const { return steady_allocations_; }

 private:
  rtcm3::Framer framer_;
  std::uint64_t bytes_ = 0;
  std::atomic<std::uint64_t> delivered_{0};
  alloc::Mark mark_;
  bool marked_ = false;
  std::uint64_t steady_allocations_ = 0;
};

ClientConfig config_for(std::uint16_t port, Version version) {
  ClientConfig config;
  config.request.host = "127.0.0.1";
  config.request.port = port;
  config.request.mountpoint = "GMSD7";
  config.request.user = "rover";
  config.request.password = "s3cret";
  config.request.version = version;
  config.connect_timeout_ns = 2'000'000'000;
  config.idle_timeout_ns = 5'000'000'000;
  config.backoff_initial_ns = 10'000'000;
  config.backoff_max_ns = 40'000'000;
  return config;
}

// Waits (bounded) until pred() holds.
bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds limit = 10s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end)
      return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

#define SKIP_WITHOUT_CAPTURE()                                                           \
  do {                                                                                   \
    if (!std::filesystem::exists(kCapture)) {                                            \
      GTEST_SKIP() << "real RTCM capture " << kCapture << " is absent (../shared/data)"; \
    }                                                                                    \
  } while (false)

const std::string kAuth = "Authorization: Basic " + base64_encode("rover:s3cret") + "\r\n";

TEST(NtripClient, Version1StreamDeliversEveryFrameOfTheRealCapture) {
  SKIP_WITHOUT_CAPTURE();
  const std::string capture = read_capture();
  std::atomic<bool> done{false};
  LoopbackCaster caster([&](CasterConnection& c, int) {
    if (c.request.find(kAuth) == std::string::npos) {
      send_all(c.fd, "HTTP/1.0 401 Unauthorized\r\n\r\n");
      return;
    }
    send_all(c.fd, "ICY 200 OK\r\n");
    for (std::size_t at = 0; at < capture.size(); at += 1000)
      send_all(c.fd, std::string_view(capture).substr(at, 1000));
    eventually([&] { return done.load(); });
  });
  hal_linux::TcpSocketConnector connector;
  FramingSink sink;
  ClientConfig config = config_for(caster.port(), Version::kV1);
  ASSERT_TRUE(validate(config).ok());
  Client client(connector, config, sink);
  std::thread runner([&] { EXPECT_TRUE(client.run().ok()); });
  EXPECT_TRUE(eventually([&] { return sink.delivered() == capture.size(); }));
  client.stop();
  runner.join();
  done = true;

  EXPECT_EQ(sink.stats().frames, 1143u);
  EXPECT_EQ(sink.stats().crc_mismatch.events, 0u);
  const ClientStats stats = client.stats();
  EXPECT_EQ(stats.connections, 1u);
  EXPECT_EQ(stats.payload_bytes, capture.size());
  EXPECT_EQ(stats.bytes_received, capture.size() + std::strlen("ICY 200 OK\r\n"));
  ASSERT_EQ(caster.requests().size(), 1u);
  EXPECT_TRUE(caster.requests()[0].starts_with("GET /GMSD7 HTTP/1.0\r\n"));
  // Streaming into the framer allocates nothing once running.
  if (alloc::hook_installed()) {
    EXPECT_EQ(sink.steady_allocations(), 0u);
  }
}

TEST(NtripClient, Version2ChunkedStreamWithGgaUploadsDeliversEveryFrame) {
  SKIP_WITHOUT_CAPTURE();
  const std::string capture = read_capture();
  const std::string gga = "$GPGGA,000000.00,3500.0000,N,13900.0000,E,1,08,1.0,10.0,M,0.0,M,,*55";
  std::string uploads;
  std::mutex uploads_mutex;
  std::atomic<bool> done{false};
  LoopbackCaster caster([&](CasterConnection& c, int) {
    send_all(c.fd,
             "HTTP/1.1 200 OK\r\nNtrip-Version: Ntrip/2.0\r\nContent-Type: gnss/data\r\n"
             "Transfer-Encoding: chunked\r\n\r\n");
    std::mt19937 rng(7);
    std::uniform_int_distribution<std::size_t> size(1, 3000);
    for (std::size_t at = 0; at < capture.size();) {
      const std::size_t n = std::min(size(rng), capture.size() - at);
      char head[32];
      std::snprintf(head, sizeof(head), "%zx\r\n", n);
      send_all(c.fd, head);
      send_all(c.fd, std::string_view(capture).substr(at, n));
      send_all(c.fd, "\r\n");
      at += n;
      const std::string got = c.receive(1ms);
      std::lock_guard lock(uploads_mutex);
      uploads += got;
    }
    // Keep the stream open until the client has sent a few GGA lines.
    for (int i = 0; i < 500 && !done; ++i) {
      const std::string got = c.receive(10ms);
      std::lock_guard lock(uploads_mutex);
      uploads += got;
    }
  });
  hal_linux::TcpSocketConnector connector;
  FramingSink sink;
  ClientConfig config = config_for(caster.port(), Version::kV2);
  config.request.gga = gga;
  config.gga_interval_ns = 20'000'000;
  Client client(connector, config, sink);
  std::thread runner([&] { EXPECT_TRUE(client.run().ok()); });
  EXPECT_TRUE(eventually([&] { return sink.delivered() == capture.size(); }));
  EXPECT_TRUE(eventually([&] { return client.stats().gga_sent >= 4; }));
  EXPECT_TRUE(eventually([&] {
    std::lock_guard lock(uploads_mutex);
    return uploads.size() >= 3 * (gga.size() + 2);
  }));
  done = true;
  client.stop();
  runner.join();

  EXPECT_EQ(sink.stats().frames, 1143u);
  ASSERT_EQ(caster.requests().size(), 1u);
  const std::string request = caster.requests()[0];
  EXPECT_NE(request.find("Ntrip-Version: Ntrip/2.0\r\n"), std::string::npos);
  EXPECT_NE(request.find("Ntrip-GGA: " + gga + "\r\n"), std::string::npos);
  EXPECT_NE(request.find(kAuth), std::string::npos);
  std::lock_guard lock(uploads_mutex);
  // Every upload is the whole sentence on its own line.
  for (std::size_t at = 0; at + gga.size() + 2 <= uploads.size(); at += gga.size() + 2)
    EXPECT_EQ(uploads.substr(at, gga.size() + 2), gga + "\r\n");
}

TEST(NtripClient, ReconnectsAfterTheCasterDropsAndLosesNoByteOfTheStream) {
  SKIP_WITHOUT_CAPTURE();
  const std::string capture = read_capture();
  const std::size_t cut = 100'003;  // mid-frame
  std::atomic<bool> done{false};
  LoopbackCaster caster([&](CasterConnection& c, int index) {
    send_all(c.fd, "ICY 200 OK\r\n");
    if (index == 0) {
      send_all(c.fd, std::string_view(capture).substr(0, cut));
      return;  // the caster drops the connection
    }
    send_all(c.fd, std::string_view(capture).substr(cut));
    eventually([&] { return done.load(); });
  });
  hal_linux::TcpSocketConnector connector;
  FramingSink sink;
  Client client(connector, config_for(caster.port(), Version::kV1), sink);
  std::thread runner([&] { EXPECT_TRUE(client.run().ok()); });
  EXPECT_TRUE(eventually([&] { return sink.delivered() == capture.size(); }));
  client.stop();
  runner.join();
  done = true;
  EXPECT_EQ(sink.stats().frames, 1143u);
  const ClientStats stats = client.stats();
  EXPECT_EQ(stats.connections, 2u);
  EXPECT_EQ(stats.drops, 1u);
  EXPECT_GE(stats.backoff_ns_total, 10'000'000u);
  EXPECT_NE(client.last_error().find("caster closed the connection (after 100015 bytes)"),
            std::string::npos)
      << client.last_error();
}

TEST(NtripClient, WrongCredentialsEndTheRunWithoutRetrying) {
  LoopbackCaster caster([&](CasterConnection& c, int) {
    send_all(c.fd, "HTTP/1.1 401 Unauthorized\r\nWWW-Authenticate: Basic realm=\"x\"\r\n\r\n");
  });
  hal_linux::TcpSocketConnector connector;
  FramingSink sink;
  ClientConfig config = config_for(caster.port(), Version::kV2);
  config.request.password = "wrong";
  Client client(connector, config, sink);
  const Status status = client.run();
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code(), Errc::kPermission);
  EXPECT_NE(status.error().message().find("refused the credentials of user \"rover\""),
            std::string::npos)
      << status.error().message();
  EXPECT_NE(status.error().message().find("127.0.0.1"), std::string::npos);
  EXPECT_EQ(client.stats().connect_attempts, 1u);
  EXPECT_EQ(caster.connections(), 1);
}

TEST(NtripClient, UnknownMountpointReportsTheSourceTable) {
  LoopbackCaster caster([&](CasterConnection& c, int) {
    send_all(c.fd,
             "SOURCETABLE 200 OK\r\nContent-Type: text/plain\r\n\r\n"
             "STR;KAMAKURA;k;RTCM 3.2;;2;GPS;SNIP;JPN;35.3;139.5;0;0;x;none;B;N;1;\r\n"
             "STR;NYA1;n;RTCM 3.3;;2;GPS;SNIP;NOR;78.9;11.9;0;0;x;none;B;N;1;\r\n"
             "ENDSOURCETABLE\r\n");
  });
  hal_linux::TcpSocketConnector connector;
  FramingSink sink;
  Client client(connector, config_for(caster.port(), Version::kV1), sink);
  const Status status = client.run();
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code(), Errc::kNotFound);
  EXPECT_NE(status.error().message().find("no mountpoint \"GMSD7\""), std::string::npos);
  EXPECT_NE(status.error().message().find("lists 2 stream(s): KAMAKURA, NYA1"), std::string::npos)
      << status.error().message();
  EXPECT_EQ(sink.delivered(), 0u);
}

TEST(NtripClient, RefusedConnectionsAreRetriedWithBackOffThenGivenUp) {
  // A port nobody listens on: bind one, note it, close it.
  std::uint16_t port = 0;
  {
    LoopbackCaster probe([](CasterConnection&, int) {});
    port = probe.port();
  }
  hal_linux::TcpSocketConnector connector;
  FramingSink sink;
  ClientConfig config = config_for(port, Version::kV2);
  config.max_failed_attempts = 3;
  Client client(connector, config, sink);
  const auto start = std::chrono::steady_clock::now();
  const Status status = client.run();
  const auto took = std::chrono::steady_clock::now() - start;
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message().find("gave up after 3 failed attempts"), std::string::npos);
  EXPECT_NE(status.error().message().find("127.0.0.1:" + std::to_string(port)), std::string::npos)
      << status.error().message();
  const ClientStats stats = client.stats();
  EXPECT_EQ(stats.connect_attempts, 3u);
  EXPECT_EQ(stats.connect_failures, 3u);
  // Back-off 10 ms then 20 ms between the three attempts.
  EXPECT_EQ(stats.backoff_ns_total, 30'000'000u);
  EXPECT_GE(took, 30ms);
}

TEST(NtripClient, ASilentStreamIsDroppedAfterTheIdleTimeout) {
  std::atomic<bool> done{false};
  LoopbackCaster caster([&](CasterConnection& c, int) {
    send_all(c.fd, "ICY 200 OK\r\n");
    eventually([&] { return done.load(); });
  });
  hal_linux::TcpSocketConnector connector;
  FramingSink sink;
  ClientConfig config = config_for(caster.port(), Version::kV1);
  config.idle_timeout_ns = 100'000'000;
  config.max_failed_attempts = 1;
  Client client(connector, config, sink);
  const Status status = client.run();
  done = true;
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code(), Errc::kTimeout);
  EXPECT_NE(status.error().message().find("no data for 0.1 s"), std::string::npos)
      << status.error().message();
  EXPECT_EQ(client.stats().idle_timeouts, 1u);
}

TEST(NtripClient, StopWakesABlockedReadPromptly) {
  std::atomic<bool> done{false};
  LoopbackCaster caster([&](CasterConnection& c, int) {
    send_all(c.fd, "ICY 200 OK\r\n");
    eventually([&] { return done.load(); });
  });
  hal_linux::TcpSocketConnector connector;
  FramingSink sink;
  Client client(connector, config_for(caster.port(), Version::kV1), sink);
  Status status = make_error(Errc::kInternal, "not run");
  std::thread runner([&] { status = client.run(); });
  ASSERT_TRUE(eventually([&] { return client.stats().connections == 1; }));
  const auto start = std::chrono::steady_clock::now();
  client.stop();
  runner.join();
  done = true;
  EXPECT_TRUE(status.ok()) << status.error().message();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);  // idle timeout is 5 s
}

TEST(NtripClient, ConfigurationErrorsNameTheField) {
  ClientConfig config = config_for(2101, Version::kV2);
  config.backoff_max_ns = 1;
  EXPECT_NE(validate(config).error().message().find("back-off"), std::string_view::npos);
  config = config_for(2101, Version::kV2);
  config.request.mountpoint.clear();
  EXPECT_NE(validate(config).error().message().find("mountpoint"), std::string_view::npos);
  config = config_for(0, Version::kV2);
  EXPECT_NE(validate(config).error().message().find("port 0"), std::string_view::npos);
}

TEST(TcpSocketConnector, UnknownHostIsNamedInTheError) {
  hal_linux::TcpSocketConnector connector;
  auto stream = connector.connect("ntrip", "no-such-host.invalid", 2101, 1'000'000'000);
  ASSERT_FALSE(stream.ok());
  EXPECT_EQ(stream.error().code(), Errc::kNotFound);
  EXPECT_NE(stream.error().message().find("no-such-host.invalid:2101"), std::string_view::npos);
}

}  // namespace
}  // namespace gici::ntrip
