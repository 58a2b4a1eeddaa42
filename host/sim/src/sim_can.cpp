#include "gici/sim/sim_can.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <vector>

namespace gici::sim {

namespace {
class Endpoint;
}  // namespace

struct SimCanBus::State {
  State(std::string bus_name, SimClock& sim_clock, std::size_t capacity)
      : name(std::move(bus_name)), clock(sim_clock), queue_frames(capacity) {}
  const std::string name;
  SimClock& clock;
  const std::size_t queue_frames;
  std::mutex mutex;
  std::vector<Endpoint*> endpoints;
  std::uint64_t sent = 0;
  std::uint64_t dropped = 0;
  bool capturing = false;
  std::vector<hal::CanFrame> captured;  // reserved by capture(); guarded by mutex
  std::uint64_t capture_dropped = 0;
  std::atomic<std::uint64_t> generation{0};
};

namespace {

class Endpoint final : public hal::CanBus {
 public:
  explicit Endpoint(std::shared_ptr<SimCanBus::State> state)
      : state_(std::move(state)), queue_(state_->queue_frames) {
    std::lock_guard lock(state_->mutex);
    state_->endpoints.push_back(this);
  }
  ~Endpoint() override {
    std::lock_guard lock(state_->mutex);
    auto& eps = state_->endpoints;
    eps.erase(std::remove(eps.begin(), eps.end(), this), eps.end());
  }
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  Status send(const hal::CanFrame& frame) override;
  Status receive(hal::CanFrame& frame, std::int64_t timeout_ns) override;
  void cancel() override {
    cancelled_.store(true);
    state_->generation.fetch_add(1);
    state_->clock.notify();
  }
  [[nodiscard]] std::string_view name() const noexcept override { return state_->name; }

  // Called with the bus mutex held.
  bool enqueue_locked(const hal::CanFrame& frame) {
    if (count_ == queue_.size())
      return false;
    queue_[(head_ + count_) % queue_.size()] = frame;
    ++count_;
    return true;
  }

 private:
  std::shared_ptr<SimCanBus::State> state_;
  std::vector<hal::CanFrame> queue_;  // ring; guarded by the bus mutex
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::atomic<bool> cancelled_{false};
};

Status Endpoint::send(const hal::CanFrame& frame) {
  Status valid = hal::validate(frame);
  if (!valid.ok())
    return valid.error().with_context(state_->name);
  {
    std::lock_guard lock(state_->mutex);
    hal::CanFrame stamped = frame;
    stamped.t_ns = state_->clock.now();
    for (Endpoint* ep : state_->endpoints) {
      if (ep != this && !ep->enqueue_locked(stamped))
        ++state_->dropped;
    }
    if (state_->capturing) {
      if (state_->captured.size() < state_->captured.capacity())
        state_->captured.push_back(stamped);
      else
        ++state_->capture_dropped;
    }
    ++state_->sent;
  }
  state_->generation.fetch_add(1);
  state_->clock.notify();
  return Status::success();
}

Status Endpoint::receive(hal::CanFrame& frame, std::int64_t timeout_ns) {
  if (timeout_ns < 0) {
    return make_error(Errc::kInvalidArgument, "{}: negative timeout {} ns", state_->name,
                      timeout_ns);
  }
  SimClock& clock = state_->clock;
  const std::int64_t deadline_ns = hal::deadline_after(clock.now(), timeout_ns);
  for (;;) {
    std::uint64_t seen = 0;
    {
      std::lock_guard lock(state_->mutex);
      if (cancelled_.load())
        return make_error(Errc::kEndOfStream, "{}: cancelled", state_->name);
      if (count_ > 0) {
        frame = queue_[head_];
        head_ = (head_ + 1) % queue_.size();
        --count_;
        return Status::success();
      }
      if (clock.now() >= deadline_ns) {
        return make_error(Errc::kTimeout, "{}: no frame within {} ns", state_->name, timeout_ns);
      }
      seen = state_->generation.load();
    }
    const auto changed = [this, seen] { return state_->generation.load() != seen; };
    if (clock.wait_until(deadline_ns, changed) == WaitOutcome::kShutdown) {
      return make_error(Errc::kEndOfStream, "{}: clock shut down", state_->name);
    }
  }
}

}  // namespace

SimCanBus::SimCanBus(std::string name, SimClock& clock, std::size_t rx_queue_frames)
    : state_(std::make_shared<State>(std::move(name), clock,
                                     std::max<std::size_t>(1, rx_queue_frames))) {}

SimCanBus::~SimCanBus() = default;

std::unique_ptr<hal::CanBus> SimCanBus::open_endpoint() {
  return std::make_unique<Endpoint>(state_);
}

std::uint64_t SimCanBus::frames_sent() const {
  std::lock_guard lock(state_->mutex);
  return state_->sent;
}

std::uint64_t SimCanBus::frames_dropped() const {
  std::lock_guard lock(state_->mutex);
  return state_->dropped;
}

Status SimCanBus::capture(std::size_t capacity_frames) {
  constexpr std::size_t kMaxFrames = std::size_t{1} << 24;
  if (capacity_frames < 1 || capacity_frames > kMaxFrames) {
    return make_error(Errc::kInvalidArgument, "{}: capture of {} frames is outside 1..{}",
                      state_->name, capacity_frames, kMaxFrames);
  }
  std::lock_guard lock(state_->mutex);
  state_->captured.reserve(capacity_frames);
  state_->capturing = true;
  return Status::success();
}

std::vector<hal::CanFrame> SimCanBus::captured() const {
  std::lock_guard lock(state_->mutex);
  return state_->captured;
}

std::uint64_t SimCanBus::capture_dropped() const {
  std::lock_guard lock(state_->mutex);
  return state_->capture_dropped;
}

}  // namespace gici::sim
