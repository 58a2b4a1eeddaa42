#include "gici/hal/linux/tcp_socket.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace gici::hal_linux {
namespace {

// Waits until fd is writable or the deadline passes; false on timeout. Cancel wins.
Result<bool> wait_writable(int fd, const CancelSignal& cancel, std::int64_t deadline_ns) {
  for (;;) {
    if (cancel.raised())
      return make_error(Errc::kEndOfStream, "cancelled");
    pollfd fds[2] = {{fd, POLLOUT, 0}, {cancel.fd(), POLLIN, 0}};
    timespec storage{};
    const timespec* limit = nullptr;
    if (deadline_ns != hal::kWaitForever) {
      std::int64_t left = deadline_ns - monotonic_now_ns();
      if (left < 0)
        left = 0;
      storage.tv_sec = static_cast<time_t>(left / 1'000'000'000);
      storage.tv_nsec = static_cast<long>(left % 1'000'000'000);
      limit = &storage;
    }
    const int n = ::ppoll(fds, 2, limit, nullptr);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      return make_error(errc_from_errno(errno), "ppoll failed: {}", std::strerror(errno));
    }
    if (n == 0)
      return false;
    if ((fds[1].revents & POLLIN) != 0)
      return make_error(Errc::kEndOfStream, "cancelled");
    if ((fds[0].revents & (POLLOUT | POLLERR | POLLHUP)) != 0)
      return true;
  }
}

Error sock_error(std::string_view label, std::string_view what, int err) {
  return make_error(errc_from_errno(err), "{}: {} failed: {}", label, what, std::strerror(err));
}

std::int64_t deadline_after(std::int64_t timeout_ns) {
  if (timeout_ns == hal::kWaitForever)
    return hal::kWaitForever;
  return monotonic_now_ns() + timeout_ns;
}

}  // namespace

TcpSocket::TcpSocket(std::string name, UniqueFd fd, CancelSignal cancel)
    : name_(std::move(name)), fd_(std::move(fd)), cancel_(std::move(cancel)) {}

Result<std::size_t> TcpSocket::read(std::span<std::uint8_t> buf, std::int64_t timeout_ns) {
  if (timeout_ns < 0)
    return make_error(Errc::kInvalidArgument, "{}: negative read timeout {} ns", name_, timeout_ns);
  if (cancel_.raised())
    return make_error(Errc::kEndOfStream, "{}: cancelled", name_);
  if (buf.empty())
    return std::size_t{0};
  const std::int64_t deadline = deadline_after(timeout_ns);
  for (;;) {
    const ssize_t n = ::recv(fd_.get(), buf.data(), buf.size(), MSG_DONTWAIT);
    if (n > 0)
      return static_cast<std::size_t>(n);
    if (n == 0)
      return make_error(Errc::kEndOfStream, "{}: connection closed by the peer", name_);
    if (errno == EINTR)
      continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK)
      return sock_error(name_, "recv", errno);
    auto ready = wait_readable(fd_.get(), cancel_, deadline);
    if (!ready)
      return ready.error().with_context(name_);
    switch (ready.value()) {
      case Readiness::kReadable:
      case Readiness::kHangUp:  // recv() tells closed from error
        continue;
      case Readiness::kTimeout:
        return std::size_t{0};
      case Readiness::kCancelled:
        return make_error(Errc::kEndOfStream, "{}: cancelled", name_);
    }
  }
}

Status TcpSocket::write(std::span<const std::uint8_t> data, std::int64_t timeout_ns) {
  if (timeout_ns < 0)
    return make_error(Errc::kInvalidArgument, "{}: negative write timeout {} ns", name_,
                      timeout_ns);
  const std::int64_t deadline = deadline_after(timeout_ns);
  std::size_t sent = 0;
  while (sent < data.size()) {
    if (cancel_.raised())
      return make_error(Errc::kEndOfStream, "{}: cancelled", name_);
    const ssize_t n =
        ::send(fd_.get(), data.data() + sent, data.size() - sent, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n >= 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (errno == EINTR)
      continue;
    if (errno == EPIPE || errno == ECONNRESET)
      return make_error(Errc::kEndOfStream, "{}: connection closed by the peer", name_);
    if (errno != EAGAIN && errno != EWOULDBLOCK)
      return sock_error(name_, "send", errno);
    auto ready = wait_writable(fd_.get(), cancel_, deadline);
    if (!ready)
      return ready.error().with_context(name_);
    if (!ready.value())
      return make_error(Errc::kTimeout, "{}: send timed out with {} of {} bytes sent", name_, sent,
                        data.size());
  }
  return {};
}

Result<std::unique_ptr<hal::TcpStream>> TcpSocketConnector::connect(std::string_view name,
                                                                    std::string_view host,
                                                                    std::uint16_t port,
                                                                    std::int64_t timeout_ns) {
  std::string label =
      std::string(name) + " (" + std::string(host) + ":" + std::to_string(port) + ")";
  if (timeout_ns < 0)
    return make_error(Errc::kInvalidArgument, "{}: negative connect timeout", label);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string host_z(host);
  const std::string port_z = std::to_string(port);
  if (const int rc = ::getaddrinfo(host_z.c_str(), port_z.c_str(), &hints, &found); rc != 0) {
    return make_error(Errc::kNotFound, "{}: cannot resolve host: {}", label, ::gai_strerror(rc));
  }
  const std::int64_t deadline = deadline_after(timeout_ns);
  Error last = make_error(Errc::kIo, "{}: no address to connect to", label);
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    UniqueFd fd(
        ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol));
    if (!fd.valid()) {
      last = sock_error(label, "socket", errno);
      continue;
    }
    auto cancel = CancelSignal::create(label);
    if (!cancel) {
      last = cancel.error();
      continue;
    }
    int rc = ::connect(fd.get(), a->ai_addr, a->ai_addrlen);
    if (rc != 0 && errno != EINPROGRESS) {
      last = sock_error(label, "connect", errno);
      continue;
    }
    if (rc != 0) {
      auto ready = wait_writable(fd.get(), cancel.value(), deadline);
      if (!ready) {
        last = ready.error().with_context(label);
        continue;
      }
      if (!ready.value()) {
        last = make_error(Errc::kTimeout, "{}: connect timed out", label);
        continue;
      }
      int err = 0;
      socklen_t len = sizeof(err);
      ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &err, &len);
      if (err != 0) {
        last = sock_error(label, "connect", err);
        continue;
      }
    }
    const int one = 1;
    ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    ::freeaddrinfo(found);
    return std::unique_ptr<hal::TcpStream>(
        new TcpSocket(std::move(label), std::move(fd), std::move(cancel.value())));
  }
  ::freeaddrinfo(found);
  return last;
}

}  // namespace gici::hal_linux
