// Replay of a recorded receiver byte stream through the simulated UART.
//
// A receiver sends each epoch's logs as one burst right after the epoch. For an
// OEM4 capture the plan recovers that timing from the log headers: frames that
// carry the same GPS time (week, milliseconds) form one burst, scheduled at
//   t_ns = start_ns + latency_ns + (GPS time of the burst - GPS time of the first burst),
// and every byte between frames (garbage, partial frames) travels with the
// burst it follows, so the UART carries the file byte for byte. Frames with
// an unknown time (time status 20 "UNKNOWN" or week 0), and frames whose time
// goes backwards, join the current burst and are counted. The simulated UART
// then delivers each burst at line rate and never lets two overlap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/sim/sim_uart.hpp"

namespace gici::replay {

struct ReplayBurst {
  std::int64_t t_ns = 0;
  std::uint64_t offset = 0;  // file offset of the burst's first byte
  std::size_t size = 0;
};

struct ReplayPlan {
  std::string source;  // file path, for messages
  std::vector<std::uint8_t> bytes;
  std::vector<ReplayBurst> bursts;
  std::uint64_t frames = 0;            // CRC-valid frames found while planning
  std::uint64_t untimed_frames = 0;    // frames with unknown time, kept in the current burst
  std::uint64_t backwards_frames = 0;  // frames whose time went backwards, kept likewise
  std::int64_t first_gps_ms = -1;      // GPS time of the first timed frame (week * 604800000 + ms)
  std::int64_t last_gps_ms = -1;
};

// Largest file a replay loads (the whole stream is held in memory).
inline constexpr std::uint64_t kMaxReplayFileBytes = 1ull << 30;

// Reads a whole file; errors name the path and the reason.
Result<std::vector<std::uint8_t>> read_file_bytes(const std::string& path,
                                                  std::uint64_t max_bytes = kMaxReplayFileBytes);

// Plans an OEM4 byte stream (see above). A stream without any timed frame
// becomes a single burst at start_ns.
Result<ReplayPlan> plan_oem4_replay(std::vector<std::uint8_t> bytes, std::string source,
                                    std::int64_t start_ns, std::int64_t latency_ns);

// Stream faults (fault-injection replays): `bytes` random bytes (a generator
// seeded with `seed`) inserted in the middle of the first burst at or after
// board time t_ns, or `bytes` bytes removed from there on (across bursts when
// the burst is shorter). Errors: no burst at or after t_ns. Return the file
// offset where the damage starts.
Result<std::uint64_t> insert_garbage(ReplayPlan& plan, std::int64_t t_ns, std::size_t bytes,
                                     std::uint64_t seed);
Result<std::uint64_t> drop_bytes(ReplayPlan& plan, std::int64_t t_ns, std::size_t bytes);

// Schedules every burst on `uart` and closes its input.
Status schedule_replay(const ReplayPlan& plan, sim::SimUart& uart);

}  // namespace gici::replay
