// Starting the firmware's threads with the scheduling the configuration asks
// for: a name, SCHED_FIFO priority and CPU affinity. Where the OS refuses
// (no CAP_SYS_NICE, CPU absent) the thread still runs, with normal scheduling,
// and the refusal is logged as a warning and recorded for the report.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <thread>

#include "gici/core/firmware_config.hpp"
#include "gici/core/result.hpp"

namespace gici::fw {

struct ThreadSetup {
  std::string name;
  ThreadConfig wanted;
  std::atomic<bool> realtime_applied{false};  // SCHED_FIFO took effect
  std::atomic<bool> affinity_applied{false};  // pinning took effect
  std::atomic<bool> started{false};
  // CPU time the thread used (CLOCK_THREAD_CPUTIME_ID at its end); -1 until it ended.
  std::atomic<std::int64_t> cpu_ns{-1};
  // Heap allocations (and their bytes) the thread's body made, from its first
  // step after the set-up above to its end (gici_alloc_counter, which the
  // firmware links); -1 until it ended.
  std::atomic<std::int64_t> allocations{-1};
  std::atomic<std::int64_t> allocated_bytes{-1};
};

// Starts `body` on a new thread configured by `setup` (which must outlive it).
std::thread start_thread(ThreadSetup& setup, std::function<void()> body);

// mlockall(MCL_CURRENT | MCL_FUTURE) when asked; a refusal is a warning.
// Returns whether memory is locked.
bool apply_memory_lock(const RealtimeConfig& config);

}  // namespace gici::fw
