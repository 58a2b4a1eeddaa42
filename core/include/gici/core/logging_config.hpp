// Configuration of the process logger (section `logging` of the firmware
// configuration). Kept apart from logging.hpp so that configuration code does
// not pull in spdlog.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "gici/core/config.hpp"

namespace gici {

namespace log {

enum class Level : std::uint8_t { kTrace, kDebug, kInfo, kWarn, kError, kOff };

inline constexpr std::array<config::EnumName<Level>, 6> kLevelNames{{{"trace", Level::kTrace},
                                                                     {"debug", Level::kDebug},
                                                                     {"info", Level::kInfo},
                                                                     {"warn", Level::kWarn},
                                                                     {"error", Level::kError},
                                                                     {"off", Level::kOff}}};

}  // namespace log

struct LoggingConfig {
  // Smallest and largest accepted async queue capacity (messages, powers of two).
  static constexpr std::int64_t kMinAsyncQueueMessages = 16;
  static constexpr std::int64_t kMaxAsyncQueueMessages = std::int64_t{1} << 20;

  log::Level level = log::Level::kInfo;
  std::size_t async_queue_messages = 8192;  // capacity of the asynchronous queue
  std::string file;                         // log file, appended to; "" = stderr only
  // GPS seconds between the firmware's status lines (solution status and
  // accuracy, fw/status_line.hpp); 0 = none.
  double status_interval_s = 1.0;

  bool operator==(const LoggingConfig&) const = default;
};

// Keys: level, async_queue, file, status_interval.
void describe(config::Visitor& v, LoggingConfig& c);

}  // namespace gici
