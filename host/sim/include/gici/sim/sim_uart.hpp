// Byte-stream model of a receiver UART.
//
// Bytes are scheduled in bursts {t_ns, bytes}. A burst starts on the line at
// t_ns, or when the line becomes free if the previous burst is still being
// sent. Bytes follow back to back at line rate (10 bits per byte, 8N1): byte k
// (0-based) of a burst starting at s arrives, i.e. its stop bit ends, at
//   s + floor((k + 1) * 10 * 1e9 / baud) ns.
// read() returns the bytes the receiver has handed on by the SimClock's time,
// with the exact arrival time of the first one.
//
// Receive FIFO model (set_receive_fifo): a UART hands received bytes to the
// driver in groups, when its FIFO reaches the trigger level or when the line
// has been idle for a number of character times after the last byte (the
// 16550 "character timeout" is 4). A group of bytes k..m is handed on at
//   arrival(k + trigger - 1)                 if those bytes follow back to back,
//   arrival(m) + idle_chars * char_time      if byte m+1 comes later than that
//                                            (or is not scheduled yet).
// The default (trigger 1) hands on every byte at its own arrival. Receiver
// overflow (a reader too slow for the line) is not modelled: bytes wait until
// read.
//
// Transmit side: every write() is kept, in order (written()). By default the
// store grows; after reserve_transmit(n) it holds at most n bytes, allocated
// there, and write() never allocates: bytes past n are dropped, counted
// (transmit_dropped) and the write fails with Errc::kOverflow. Line timing of
// the transmit side is not modelled.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "gici/hal/uart.hpp"
#include "gici/sim/sim_clock.hpp"

namespace gici::sim {

class SimUart final : public hal::Uart {
 public:
  SimUart(std::string name, SimClock& clock, std::uint32_t baud);

  // Receive FIFO trigger level (1..4096 bytes) and idle timeout in character
  // times (>= 1 when trigger > 1). Set before reading starts.
  Status set_receive_fifo(std::size_t trigger_bytes, int idle_char_times);
  [[nodiscard]] std::size_t fifo_trigger_bytes() const noexcept { return fifo_trigger_; }

  // Feeding side (any thread, may allocate).
  // Schedules a burst starting at t_ns (or when the line is free).
  Status schedule(std::int64_t t_ns, std::span<const std::uint8_t> bytes);
  // No more bursts will come: once all scheduled bytes are read, read()
  // returns Errc::kEndOfStream.
  void close_input();
  // Arrival time of the last byte scheduled so far (the line is busy until then).
  [[nodiscard]] std::int64_t line_free_ns() const;
  // Bytes scheduled but not yet read.
  [[nodiscard]] std::size_t pending_bytes() const;
  // Everything the driver wrote, in order (a copy).
  [[nodiscard]] std::vector<std::uint8_t> written() const;
  // Bounds the transmit store to `capacity_bytes` (allocated here; 1 .. 1 GiB).
  Status reserve_transmit(std::size_t capacity_bytes);
  // Bytes write() could not keep (the reserved store was full).
  [[nodiscard]] std::uint64_t transmit_dropped() const;

  // hal::Uart. read() and cancel() allocate nothing.
  Result<hal::UartRead> read(std::span<std::uint8_t> buf, std::int64_t timeout_ns) override;
  Status write(std::span<const std::uint8_t> data) override;
  void cancel() override;
  [[nodiscard]] std::uint32_t baud() const noexcept override { return baud_; }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  struct Burst {
    std::int64_t start_ns;
    std::vector<std::uint8_t> bytes;
  };
  struct Cursor {
    std::size_t burst = 0;
    std::size_t offset = 0;
  };
  // When the FIFO group starting at `from` is handed on, and its length.
  struct Group {
    std::int64_t handed_on_ns = 0;
    std::size_t bytes = 0;
  };
  [[nodiscard]] Group group_at_locked(Cursor from) const noexcept;
  [[nodiscard]] bool advance(Cursor& c) const noexcept;  // false at the end of the schedule
  // Copies handed-on bytes into buf; returns the count and sets *t_first_ns.
  std::size_t take_arrived_locked(std::span<std::uint8_t> buf, std::int64_t now_ns,
                                  std::int64_t* t_first_ns);
  [[nodiscard]] std::int64_t arrival_ns(const Burst& burst, std::size_t index) const noexcept;
  // When the next unread byte is handed on, or kWaitForever if none is scheduled.
  [[nodiscard]] std::int64_t next_handed_on_locked() const noexcept;
  void bump();

  const std::string name_;
  SimClock& clock_;
  const std::uint32_t baud_;
  mutable std::mutex mutex_;
  std::deque<Burst> bursts_;  // bursts_[0 .. read_burst_) are fully read
  std::size_t read_burst_ = 0;
  std::size_t read_offset_ = 0;  // next unread byte in bursts_[read_burst_]
  std::size_t pending_ = 0;
  std::size_t visible_ = 0;  // unread bytes already handed on by the FIFO
  std::size_t fifo_trigger_ = 1;
  std::int64_t fifo_idle_ns_ = 0;
  std::int64_t line_free_ns_ = 0;
  bool line_used_ = false;
  bool input_closed_ = false;
  std::vector<std::uint8_t> written_;
  std::size_t transmit_capacity_ = 0;  // 0: unbounded
  std::uint64_t transmit_dropped_ = 0;
  std::atomic<bool> cancelled_{false};
  std::atomic<std::uint64_t> generation_{0};  // bumped on every change a reader waits for
};

}  // namespace gici::sim
