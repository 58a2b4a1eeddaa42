#include "gici/replay/receiver_replay.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <utility>

#include "gici/drivers/tersus/oem4_framer.hpp"

namespace gici::replay {
namespace {

constexpr std::int64_t kMsPerWeek = 604'800'000;
constexpr std::uint8_t kTimeStatusUnknown = 20;

struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};

// Collects the burst boundaries while the framer walks the stream.
class BurstPlanner final : public drivers::tersus::Oem4Sink {
 public:
  BurstPlanner(ReplayPlan& plan, std::int64_t start_ns, std::int64_t latency_ns)
      : plan_(plan), start_ns_(start_ns), latency_ns_(latency_ns) {}

  void on_frame(const drivers::tersus::Oem4Frame& frame) override {
    ++plan_.frames;
    const auto& h = frame.header;
    if (h.time_status == kTimeStatusUnknown || h.week == 0) {
      ++plan_.untimed_frames;
      return;
    }
    const std::int64_t gps_ms = std::int64_t{h.week} * kMsPerWeek + h.gps_ms;
    if (plan_.first_gps_ms < 0) {
      plan_.first_gps_ms = gps_ms;
      start_burst(0, gps_ms);  // everything before the first timed frame rides along
      return;
    }
    if (gps_ms < plan_.last_gps_ms) {
      ++plan_.backwards_frames;
      return;
    }
    if (gps_ms > plan_.last_gps_ms) {
      start_burst(frame.offset, gps_ms);
    }
  }

  void finish(std::size_t total_bytes) {
    if (plan_.bursts.empty()) {
      plan_.bursts.push_back({start_ns_, 0, total_bytes});
      return;
    }
    for (std::size_t i = 0; i < plan_.bursts.size(); ++i) {
      const std::uint64_t end =
          i + 1 < plan_.bursts.size() ? plan_.bursts[i + 1].offset : total_bytes;
      plan_.bursts[i].size = static_cast<std::size_t>(end - plan_.bursts[i].offset);
    }
  }

 private:
  void start_burst(std::uint64_t offset, std::int64_t gps_ms) {
    plan_.last_gps_ms = gps_ms;
    const std::int64_t t_ns = start_ns_ + latency_ns_ + (gps_ms - plan_.first_gps_ms) * 1'000'000;
    plan_.bursts.push_back({t_ns, offset, 0});
  }

  ReplayPlan& plan_;
  std::int64_t start_ns_;
  std::int64_t latency_ns_;
};

}  // namespace

Result<std::vector<std::uint8_t>> read_file_bytes(const std::string& path,
                                                  std::uint64_t max_bytes) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) {
    return make_error(errno == ENOENT ? Errc::kNotFound : Errc::kIo, "{}: cannot open: {}", path,
                      std::strerror(errno));
  }
  std::vector<std::uint8_t> bytes;
  std::uint8_t buffer[65536];
  for (;;) {
    const std::size_t n = std::fread(buffer, 1, sizeof(buffer), file.get());
    if (bytes.size() + n > max_bytes) {
      return make_error(Errc::kOutOfRange, "{}: larger than the replay limit of {} bytes", path,
                        max_bytes);
    }
    bytes.insert(bytes.end(), buffer, buffer + n);
    if (n < sizeof(buffer)) {
      if (std::ferror(file.get()) != 0) {
        return make_error(Errc::kIo, "{}: read failed at offset {}: {}", path, bytes.size(),
                          std::strerror(errno));
      }
      return bytes;
    }
  }
}

Result<ReplayPlan> plan_oem4_replay(std::vector<std::uint8_t> bytes, std::string source,
                                    std::int64_t start_ns, std::int64_t latency_ns) {
  ReplayPlan plan;
  plan.source = std::move(source);
  plan.bytes = std::move(bytes);
  BurstPlanner planner(plan, start_ns, latency_ns);
  drivers::tersus::Oem4Framer framer;
  framer.feed(plan.bytes, planner);
  framer.finish(planner);
  planner.finish(plan.bytes.size());
  return plan;
}

namespace {

Result<std::size_t> burst_at(const ReplayPlan& plan, std::int64_t t_ns) {
  for (std::size_t i = 0; i < plan.bursts.size(); ++i) {
    if (plan.bursts[i].t_ns >= t_ns && plan.bursts[i].size > 0)
      return i;
  }
  return make_error(Errc::kOutOfRange, "{}: no receiver burst at or after board time {:.3f} s",
                    plan.source, static_cast<double>(t_ns) * 1e-9);
}

}  // namespace

Result<std::uint64_t> insert_garbage(ReplayPlan& plan, std::int64_t t_ns, std::size_t bytes,
                                     std::uint64_t seed) {
  auto index = burst_at(plan, t_ns);
  if (!index.ok())
    return index.error();
  ReplayBurst& burst = plan.bursts[*index];
  const std::uint64_t at = burst.offset + burst.size / 2;
  std::mt19937_64 gen(seed);
  std::vector<std::uint8_t> garbage(bytes);
  for (std::uint8_t& b : garbage)
    b = static_cast<std::uint8_t>(gen() >> 56);
  plan.bytes.insert(plan.bytes.begin() + static_cast<std::ptrdiff_t>(at), garbage.begin(),
                    garbage.end());
  burst.size += bytes;
  for (std::size_t i = *index + 1; i < plan.bursts.size(); ++i)
    plan.bursts[i].offset += bytes;
  return at;
}

Result<std::uint64_t> drop_bytes(ReplayPlan& plan, std::int64_t t_ns, std::size_t bytes) {
  auto index = burst_at(plan, t_ns);
  if (!index.ok())
    return index.error();
  const ReplayBurst& first = plan.bursts[*index];
  const std::uint64_t at = first.offset + first.size / 2;
  const std::uint64_t end = std::min<std::uint64_t>(at + bytes, plan.bytes.size());
  for (ReplayBurst& b : plan.bursts) {
    const std::uint64_t b_end = b.offset + b.size;
    const std::uint64_t cut_begin = std::max<std::uint64_t>(b.offset, at);
    const std::uint64_t cut_end = std::min<std::uint64_t>(b_end, end);
    const std::uint64_t cut = cut_end > cut_begin ? cut_end - cut_begin : 0;
    const std::uint64_t before = b.offset > at ? std::min<std::uint64_t>(b.offset, end) - at : 0;
    b.offset -= before;
    b.size -= cut;
  }
  plan.bytes.erase(plan.bytes.begin() + static_cast<std::ptrdiff_t>(at),
                   plan.bytes.begin() + static_cast<std::ptrdiff_t>(end));
  return at;
}

Status schedule_replay(const ReplayPlan& plan, sim::SimUart& uart) {
  const std::span<const std::uint8_t> all(plan.bytes);
  for (const ReplayBurst& burst : plan.bursts) {
    if (burst.size == 0)
      continue;
    GICI_RETURN_IF_ERROR(uart.schedule(burst.t_ns, all.subspan(burst.offset, burst.size)));
  }
  uart.close_input();
  return Status::success();
}

}  // namespace gici::replay
