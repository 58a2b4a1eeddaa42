// TCP client sockets: name resolution with getaddrinfo, a non-blocking connect
// bounded by a timeout, reads and writes that wait with ppoll on the socket and
// a cancel eventfd (no polling loop).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "gici/hal/linux/fd.hpp"
#include "gici/hal/tcp.hpp"

namespace gici::hal_linux {

class TcpSocket final : public hal::TcpStream {
 public:
  TcpSocket(std::string name, UniqueFd fd, CancelSignal cancel);

  Result<std::size_t> read(std::span<std::uint8_t> buf, std::int64_t timeout_ns) override;
  Status write(std::span<const std::uint8_t> data, std::int64_t timeout_ns) override;
  void cancel() override { cancel_.raise(); }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  const std::string name_;  // "<name> (<host>:<port>)"
  UniqueFd fd_;
  CancelSignal cancel_;
};

class TcpSocketConnector final : public hal::TcpConnector {
 public:
  Result<std::unique_ptr<hal::TcpStream>> connect(std::string_view name, std::string_view host,
                                                  std::uint16_t port,
                                                  std::int64_t timeout_ns) override;
};

}  // namespace gici::hal_linux
