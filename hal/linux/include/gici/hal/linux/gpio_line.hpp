// An interrupt input through the Linux GPIO character device (uAPI v2,
// /dev/gpiochipN): one line requested as an input with edge detection. The
// kernel stamps each edge with CLOCK_MONOTONIC (the board clock) in its
// interrupt handler, so the time does not depend on when this thread runs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "gici/hal/gpio.hpp"
#include "gici/hal/linux/fd.hpp"

namespace gici::hal_linux {

class GpioInterruptLine final : public hal::InterruptLine {
 public:
  enum class Edge : std::uint8_t { kRising, kFalling };

  // Requests line `offset` of `chip_path` (e.g. "/dev/gpiochip0") as an input
  // with `edge` detection. Errors name the device, the path and the reason.
  static Result<std::unique_ptr<GpioInterruptLine>> open(std::string name, std::string chip_path,
                                                         std::uint32_t offset, Edge edge);

  Result<hal::InterruptEdge> wait_edge(std::int64_t timeout_ns) override;
  void cancel() override { cancel_.raise(); }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  GpioInterruptLine(std::string name, std::string path, UniqueFd line, CancelSignal cancel);
  // Reads every queued event without blocking; returns whether one was new.
  Result<bool> drain();

  const std::string name_;
  const std::string path_;
  UniqueFd line_;
  CancelSignal cancel_;
  hal::InterruptEdge latest_{};
  std::uint64_t returned_sequence_ = 0;
};

}  // namespace gici::hal_linux
