#include "gici/core/logging_config.hpp"

namespace gici {

void describe(config::Visitor& v, LoggingConfig& c) {
  v.field("level", c.level, log::kLevelNames);
  v.field("async_queue", c.async_queue_messages,
          config::power_of_two(LoggingConfig::kMinAsyncQueueMessages,
                               LoggingConfig::kMaxAsyncQueueMessages));
  v.field("file", c.file);
  v.field("status_interval", c.status_interval_s, config::RealRange{0.0, 86400.0});
}

}  // namespace gici
