#include "gici/hal/linux/gpio_line.hpp"

#include <fcntl.h>
#include <linux/gpio.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "gici/hal/clock.hpp"

namespace gici::hal_linux {

Result<std::unique_ptr<GpioInterruptLine>> GpioInterruptLine::open(std::string name,
                                                                   std::string chip_path,
                                                                   std::uint32_t offset,
                                                                   Edge edge) {
  UniqueFd chip(::open(chip_path.c_str(), O_RDONLY | O_CLOEXEC));
  if (!chip.valid())
    return os_error(name, chip_path, "open", errno);
  gpio_v2_line_request request{};
  request.offsets[0] = offset;
  request.num_lines = 1;
  std::strncpy(request.consumer, "gici-fw", sizeof(request.consumer) - 1);
  request.config.flags =
      GPIO_V2_LINE_FLAG_INPUT |
      (edge == Edge::kRising ? GPIO_V2_LINE_FLAG_EDGE_RISING : GPIO_V2_LINE_FLAG_EDGE_FALLING);
  request.event_buffer_size = 64;
  if (::ioctl(chip.get(), GPIO_V2_GET_LINE_IOCTL, &request) < 0)
    return os_error(name, chip_path, "GPIO_V2_GET_LINE_IOCTL", errno);
  UniqueFd line(request.fd);
  const int flags = ::fcntl(line.get(), F_GETFL);
  if (flags < 0 || ::fcntl(line.get(), F_SETFL, flags | O_NONBLOCK) < 0)
    return os_error(name, chip_path, "fcntl(O_NONBLOCK)", errno);
  auto cancel = CancelSignal::create(name);
  if (!cancel.ok())
    return cancel.error();
  return std::unique_ptr<GpioInterruptLine>(new GpioInterruptLine(
      std::move(name), std::move(chip_path), std::move(line), std::move(cancel.value())));
}

GpioInterruptLine::GpioInterruptLine(std::string name, std::string path, UniqueFd line,
                                     CancelSignal cancel)
    : name_(std::move(name)),
      path_(std::move(path)),
      line_(std::move(line)),
      cancel_(std::move(cancel)) {}

Result<bool> GpioInterruptLine::drain() {
  std::array<gpio_v2_line_event, 16> events{};
  for (;;) {
    const ssize_t n = ::read(line_.get(), events.data(), sizeof(events));
    if (n < 0) {
      if (errno == EINTR)
        continue;
      if (errno == EAGAIN)
        break;
      return os_error(name_, path_, "read", errno);
    }
    const std::size_t count = static_cast<std::size_t>(n) / sizeof(gpio_v2_line_event);
    if (count == 0)
      break;
    const gpio_v2_line_event& e = events[count - 1];
    // line_seqno counts the line's edges from 1, so a jump shows missed ones.
    latest_ = hal::InterruptEdge{static_cast<std::int64_t>(e.timestamp_ns), e.line_seqno};
    if (count < events.size())
      break;
  }
  return latest_.sequence > returned_sequence_;
}

Result<hal::InterruptEdge> GpioInterruptLine::wait_edge(std::int64_t timeout_ns) {
  if (timeout_ns < 0) {
    return make_error(Errc::kInvalidArgument, "{}: negative timeout {} ns", name_, timeout_ns);
  }
  const std::int64_t deadline_ns = hal::deadline_after(monotonic_now_ns(), timeout_ns);
  for (;;) {
    if (cancel_.raised())
      return make_error(Errc::kEndOfStream, "{}: cancelled", name_);
    auto fresh = drain();
    if (!fresh.ok())
      return fresh.error();
    if (fresh.value()) {
      returned_sequence_ = latest_.sequence;
      return latest_;
    }
    auto ready = wait_readable(line_.get(), cancel_, deadline_ns);
    if (!ready.ok())
      return ready.error();
    switch (ready.value()) {
      case Readiness::kReadable:
        continue;
      case Readiness::kTimeout:
        return make_error(Errc::kTimeout, "{} ({}): no edge within {} ns", name_, path_,
                          timeout_ns);
      case Readiness::kCancelled:
        return make_error(Errc::kEndOfStream, "{}: cancelled", name_);
      case Readiness::kHangUp:
        return make_error(Errc::kIo, "{} ({}): line closed", name_, path_);
    }
  }
}

}  // namespace gici::hal_linux
