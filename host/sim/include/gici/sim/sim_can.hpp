// An in-process CAN bus: every frame sent by one endpoint is received by all
// the others (like SocketCAN's local loopback, the sender does not receive its
// own frames). Delivery is immediate; arbitration and bus timing are not
// modelled. Each endpoint has a fixed receive queue; when it is full, new
// frames for it are dropped and counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gici/hal/can.hpp"
#include "gici/sim/sim_clock.hpp"

namespace gici::sim {

class SimCanBus {
 public:
  SimCanBus(std::string name, SimClock& clock, std::size_t rx_queue_frames = 64);
  ~SimCanBus();
  SimCanBus(const SimCanBus&) = delete;
  SimCanBus& operator=(const SimCanBus&) = delete;

  // A new endpoint on this bus (its queue is allocated here). Endpoints may
  // outlive the SimCanBus object; the SimClock must outlive them all.
  [[nodiscard]] std::unique_ptr<hal::CanBus> open_endpoint();

  [[nodiscard]] std::uint64_t frames_sent() const;
  // Frames dropped because a receiver's queue was full.
  [[nodiscard]] std::uint64_t frames_dropped() const;

  // A bus monitor: from now on every frame sent is also kept, with its board
  // time, in a store of `capacity_frames` allocated here (1 .. 16 Mi); a send
  // never allocates for it. Frames past the capacity are not kept and are
  // counted (capture_dropped); the send itself still succeeds.
  Status capture(std::size_t capacity_frames);
  // The kept frames in the order sent (a copy).
  [[nodiscard]] std::vector<hal::CanFrame> captured() const;
  [[nodiscard]] std::uint64_t capture_dropped() const;

  struct State;

 private:
  std::shared_ptr<State> state_;
};

}  // namespace gici::sim
