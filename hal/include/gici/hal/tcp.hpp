// A TCP byte stream (a correction caster, a remote logger) and the factory that
// opens one. Drivers speak protocols over hal::TcpStream and never see sockets.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "gici/core/result.hpp"
#include "gici/hal/clock.hpp"

namespace gici::hal {

class TcpStream {
 public:
  virtual ~TcpStream() = default;

  // Reads up to buf.size() bytes. Returns as soon as at least one byte is
  // available; waits at most timeout_ns (0: do not wait; kWaitForever: no
  // limit). A timeout is not an error: the result is 0 bytes.
  // Errors: Errc::kEndOfStream when the peer closed the connection or after
  // cancel(); Errc::kInvalidArgument for a negative timeout; Errc::kIo.
  virtual Result<std::size_t> read(std::span<std::uint8_t> buf, std::int64_t timeout_ns) = 0;

  // Writes all of `data`, waiting at most timeout_ns for the socket to take it.
  // Errors: Errc::kTimeout, Errc::kEndOfStream (peer gone or cancelled), Errc::kIo.
  virtual Status write(std::span<const std::uint8_t> data, std::int64_t timeout_ns) = 0;

  // Wakes a blocked read()/write(); from then on both return Errc::kEndOfStream.
  // Safe to call from any thread.
  virtual void cancel() = 0;

  // "<name> (<host>:<port>)", for messages.
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
};

class TcpConnector {
 public:
  virtual ~TcpConnector() = default;

  // Opens a connection to host:port within timeout_ns. `name` labels the
  // stream in messages ("ntrip"). Errors name the host, the port and the reason
  // (Errc::kNotFound for an unknown host, Errc::kTimeout, Errc::kIo for a refused
  // connection).
  virtual Result<std::unique_ptr<TcpStream>> connect(std::string_view name, std::string_view host,
                                                     std::uint16_t port,
                                                     std::int64_t timeout_ns) = 0;
};

}  // namespace gici::hal
