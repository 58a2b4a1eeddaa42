#include "gici/fw/threads.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/logging.hpp"

namespace gici::fw {
namespace {

void apply_name(const ThreadSetup& setup) {
  char name[16] = {};  // the kernel keeps 15 characters
  std::strncpy(name, setup.name.c_str(), sizeof(name) - 1);
  pthread_setname_np(pthread_self(), name);
}

bool apply_affinity(const ThreadSetup& setup) {
  if (setup.wanted.cpu < 0)
    return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<unsigned>(setup.wanted.cpu), &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  if (rc != 0) {
    GICI_LOG_WARN("thread '{}': pinning to CPU {} refused ({}); running on any CPU", setup.name,
                  setup.wanted.cpu, std::strerror(rc));
    return false;
  }
  return true;
}

bool apply_priority(const ThreadSetup& setup) {
  if (setup.wanted.priority <= 0)
    return false;
  sched_param param{};
  param.sched_priority = setup.wanted.priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc != 0) {
    GICI_LOG_WARN(
        "thread '{}': SCHED_FIFO priority {} refused ({}); running with normal scheduling",
        setup.name, setup.wanted.priority, std::strerror(rc));
    return false;
  }
  return true;
}

}  // namespace

std::thread start_thread(ThreadSetup& setup, std::function<void()> body) {
  return std::thread([&setup, body = std::move(body)] {
    apply_name(setup);
    setup.affinity_applied.store(apply_affinity(setup));
    setup.realtime_applied.store(apply_priority(setup));
    setup.started.store(true);
    const alloc::Mark mark;
    body();
    setup.allocations.store(static_cast<std::int64_t>(mark.thread_allocations()));
    setup.allocated_bytes.store(static_cast<std::int64_t>(mark.thread_bytes()));
    timespec cpu{};
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu) == 0)
      setup.cpu_ns.store(static_cast<std::int64_t>(cpu.tv_sec) * 1'000'000'000 + cpu.tv_nsec);
  });
}

bool apply_memory_lock(const RealtimeConfig& config) {
  if (!config.mlockall)
    return false;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    GICI_LOG_WARN("realtime.mlockall: mlockall refused ({}); memory may be paged",
                  std::strerror(errno));
    return false;
  }
  return true;
}

}  // namespace gici::fw
