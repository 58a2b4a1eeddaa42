#include "gici/ntrip/client.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <string>

#include "gici/core/logging.hpp"

namespace gici::ntrip {
namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

// A failed connection: the error and whether a retry could mend it.
struct Outcome {
  Status status;
  bool permanent = false;
};

}  // namespace

Status validate(const ClientConfig& config) {
  auto request = build_request(config.request);
  if (!request)
    return request.error();
  if (config.request.port == 0)
    return make_error(Errc::kInvalidArgument, "ntrip: port 0 is not a caster port");
  if (config.connect_timeout_ns <= 0 || config.idle_timeout_ns <= 0)
    return make_error(Errc::kOutOfRange, "ntrip: connect and idle timeouts must be positive");
  if (config.gga_interval_ns < 0)
    return make_error(Errc::kOutOfRange, "ntrip: GGA interval must not be negative");
  if (config.backoff_initial_ns <= 0 || config.backoff_max_ns < config.backoff_initial_ns)
    return make_error(Errc::kOutOfRange,
                      "ntrip: back-off must be positive with backoff_max >= backoff_initial");
  if (config.receive_buffer_bytes < 64 || config.receive_buffer_bytes > (1u << 20))
    return make_error(Errc::kOutOfRange, "ntrip: receive buffer of {} bytes not in [64, 1 MiB]",
                      config.receive_buffer_bytes);
  if (config.request.gga.size() > Client::kMaxGgaBytes)
    return make_error(Errc::kOutOfRange, "ntrip: GGA sentence longer than {} bytes",
                      Client::kMaxGgaBytes);
  return {};
}

// Counts payload bytes on their way to the user's sink.
class Client::CountingSink final : public PayloadSink {
 public:
  explicit CountingSink(PayloadSink& inner) : inner_(inner) {}
  void on_payload(std::span<const std::uint8_t> bytes) override {
    payload_ += bytes.size();
    inner_.on_payload(bytes);
  }
  std::uint64_t payload_ = 0;

 private:
  PayloadSink& inner_;
};

Client::Client(hal::TcpConnector& connector, ClientConfig config, PayloadSink& sink)
    : connector_(connector),
      config_(std::move(config)),
      sink_(sink),
      buffer_(std::max<std::size_t>(config_.receive_buffer_bytes, 64)) {
  set_gga(config_.request.gga);
}

void Client::stop() noexcept {
  stop_.store(true, std::memory_order_release);
  std::lock_guard lock(mutex_);
  if (current_ != nullptr)
    current_->cancel();
  wake_.notify_all();
}

void Client::set_gga(std::string_view sentence) noexcept {
  while (!sentence.empty() && (sentence.back() == '\n' || sentence.back() == '\r'))
    sentence.remove_suffix(1);
  std::lock_guard lock(mutex_);
  gga_length_ = std::min(sentence.size(), gga_.size());
  std::memcpy(gga_.data(), sentence.data(), gga_length_);
}

ClientStats Client::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::string Client::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

void Client::record_failure(const Error& error) {
  std::lock_guard lock(mutex_);
  last_error_.assign(error.message());
}

Status Client::upload_gga(hal::TcpStream& stream) {
  std::array<std::uint8_t, kMaxGgaBytes + 2> line{};
  std::size_t length = 0;
  {
    std::lock_guard lock(mutex_);
    length = gga_length_;
    std::memcpy(line.data(), gga_.data(), length);
  }
  if (length == 0)
    return {};
  line[length++] = '\r';
  line[length++] = '\n';
  GICI_RETURN_IF_ERROR(stream.write(std::span(line.data(), length), config_.connect_timeout_ns));
  std::lock_guard lock(mutex_);
  ++stats_.gga_sent;
  return {};
}

Status Client::run() {
  const Request& request = config_.request;
  std::int64_t backoff = config_.backoff_initial_ns;
  std::uint32_t failures = 0;
  while (!stopping()) {
    bool delivered = false;
    Status status = session(delivered);
    if (stopping())
      return {};
    const bool permanent =
        status.error().code() == Errc::kPermission || status.error().code() == Errc::kNotFound;
    record_failure(status.error());
    if (permanent) {
      GICI_LOG_ERROR("{}", status.error().message());
      return status;
    }
    if (delivered) {
      failures = 0;
      backoff = config_.backoff_initial_ns;
    }
    ++failures;
    if (config_.max_failed_attempts != 0 && failures >= config_.max_failed_attempts) {
      return make_error(status.error().code(), "{} (gave up after {} failed attempts)",
                        status.error().message(), failures);
    }
    GICI_LOG_WARN("{}; reconnecting to {}:{}/{} in {:.3f} s", status.error().message(),
                  request.host, request.port, request.mountpoint, seconds(backoff));
    std::unique_lock lock(mutex_);
    stats_.backoff_ns_total += static_cast<std::uint64_t>(backoff);
    wake_.wait_for(lock, std::chrono::nanoseconds(backoff), [this] { return stopping(); });
    backoff = std::min(backoff * 2, config_.backoff_max_ns);
  }
  return {};
}

Status Client::session(bool& delivered_data) {
  const Request& base = config_.request;
  {
    std::lock_guard lock(mutex_);
    ++stats_.connect_attempts;
  }
  auto connected = connector_.connect("ntrip", base.host, base.port, config_.connect_timeout_ns);
  if (!connected) {
    std::lock_guard lock(mutex_);
    ++stats_.connect_failures;
    // An unknown host is worth retrying (the network may come up): not kNotFound.
    return Error(connected.error().code() == Errc::kNotFound ? Errc::kIo : connected.error().code(),
                 connected.error().message());
  }
  std::unique_ptr<hal::TcpStream> stream = std::move(connected.value());
  {
    std::lock_guard lock(mutex_);
    if (stopping())
      return {};
    current_ = stream.get();
  }
  struct Release {
    Client& client;
    ~Release() {
      std::lock_guard lock(client.mutex_);
      client.current_ = nullptr;
    }
  } release{*this};

  Request request = base;
  {
    std::lock_guard lock(mutex_);
    request.gga.assign(gga_.data(), gga_length_);
  }
  auto text = build_request(request);
  if (!text)
    return text.error();
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(text.value().data());
  GICI_RETURN_IF_ERROR(
      stream->write(std::span(bytes, text.value().size()), config_.connect_timeout_ns));
  if (!request.gga.empty()) {
    std::lock_guard lock(mutex_);
    ++stats_.gga_sent;
  }

  parser_.reset();
  CountingSink counting(sink_);
  const std::string where = fmt::format("ntrip {}:{}/{}", base.host, base.port, base.mountpoint);
  bool streaming = false;
  std::uint64_t received = 0;
  std::int64_t last_byte = now_ns();
  std::int64_t next_gga = last_byte + config_.gga_interval_ns;

  const auto count_failure = [&] {
    std::lock_guard lock(mutex_);
    if (streaming) {
      ++stats_.drops;
    } else {
      ++stats_.reply_failures;
    }
  };
  const auto fail = [&](Errc code, std::string_view why) -> Status {
    count_failure();
    return make_error(code, "{}: {} (after {} bytes)", where, why, received);
  };

  bool table_complete = false;
  while (!table_complete) {
    const std::int64_t now = now_ns();
    std::int64_t wait = config_.idle_timeout_ns - (now - last_byte);
    if (streaming && config_.gga_interval_ns > 0)
      wait = std::min(wait, next_gga - now);
    auto read = stream->read(buffer_, std::max<std::int64_t>(wait, 0));
    if (!read) {
      if (stopping())
        return {};
      if (parser_.reply() == Reply::kSourceTable)
        break;  // the table ended with the connection
      if (read.error().code() == Errc::kEndOfStream)
        return fail(Errc::kEndOfStream, "caster closed the connection");
      return fail(read.error().code(), read.error().message());
    }
    const std::size_t n = read.value();
    const std::int64_t after = now_ns();
    if (n == 0) {
      if (after - last_byte >= config_.idle_timeout_ns) {
        {
          std::lock_guard lock(mutex_);
          ++stats_.idle_timeouts;
        }
        return fail(Errc::kTimeout,
                    fmt::format("no data for {:.1f} s", seconds(config_.idle_timeout_ns)));
      }
    } else {
      last_byte = after;
      received += n;
      const std::uint64_t before = counting.payload_;
      const Status fed = parser_.feed(std::span(buffer_.data(), n), counting);
      {
        std::lock_guard lock(mutex_);
        stats_.bytes_received += n;
        stats_.payload_bytes += counting.payload_ - before;
      }
      if (counting.payload_ > before)
        delivered_data = true;
      if (!fed)
        return fail(Errc::kParse, fed.error().message());
      switch (parser_.reply()) {
        case Reply::kPending:
          break;
        case Reply::kStream:
          if (!streaming) {
            streaming = true;
            {
              std::lock_guard lock(mutex_);
              ++stats_.connections;
            }
            GICI_LOG_INFO("{}: streaming ({}{})", where, parser_.status_line(),
                          parser_.chunked() ? ", chunked" : "");
          }
          if (parser_.finished())
            return fail(Errc::kEndOfStream, "caster ended the chunked stream");
          break;
        case Reply::kSourceTable:
          table_complete = parser_.finished();
          break;
        case Reply::kUnauthorized:
          count_failure();
          return make_error(Errc::kPermission,
                            "{}: caster refused the credentials of user \"{}\" ({})", where,
                            base.user, parser_.status_line());
        case Reply::kNotFound:
          count_failure();
          return make_error(Errc::kNotFound, "{}: caster has no such mountpoint ({})", where,
                            parser_.status_line());
        case Reply::kOtherStatus:
          return fail(Errc::kIo, fmt::format("caster answered \"{}\"", parser_.status_line()));
      }
    }
    if (!table_complete && streaming && config_.gga_interval_ns > 0 && now_ns() >= next_gga) {
      if (auto sent = upload_gga(*stream); !sent) {
        if (stopping())
          return {};
        return fail(sent.error().code(), sent.error().message());
      }
      next_gga += config_.gga_interval_ns;
      if (next_gga < now_ns())
        next_gga = now_ns() + config_.gga_interval_ns;
    }
  }
  count_failure();
  return make_error(Errc::kNotFound,
                    "{}: caster has no mountpoint \"{}\"; its source table lists {} stream(s): {}",
                    where, base.mountpoint, parser_.stats().source_table_entries,
                    parser_.source_table_mounts().empty() ? std::string_view("(none)")
                                                          : parser_.source_table_mounts());
}

}  // namespace gici::ntrip
