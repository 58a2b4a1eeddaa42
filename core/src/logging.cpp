#include "gici/core/logging.hpp"

#include <pthread.h>
#include <spdlog/async.h>
#include <spdlog/async_logger.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <cerrno>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "gici/core/config_yaml.hpp"

namespace gici::log {
namespace {

constexpr std::size_t kWorkerThreads = 1;

void name_worker_thread() {
  pthread_setname_np(pthread_self(), "gici-log");
}

void configure(spdlog::logger& logger, spdlog::level::level_enum level) {
  logger.set_pattern(std::string(kPattern));
  logger.set_level(level);
  logger.flush_on(spdlog::level::warn);
}

// A sink appending to `path`; opened here first so that the error names the
// file and the operating system's reason.
Result<spdlog::sink_ptr> open_file_sink(const std::string& path) {
  errno = 0;
  std::FILE* probe = std::fopen(path.c_str(), "ab");
  if (probe == nullptr) {
    const int error = errno != 0 ? errno : EIO;
    const Errc code = error == ENOENT                       ? Errc::kNotFound
                      : (error == EACCES || error == EPERM) ? Errc::kPermission
                                                            : Errc::kIo;
    return make_error(code, "logging.file ({}): open failed: {}", path,
                      std::generic_category().message(error));
  }
  std::fclose(probe);
  return spdlog::sink_ptr(std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, false));
}

Result<std::vector<spdlog::sink_ptr>> make_sinks(const LoggingConfig& cfg) {
  std::vector<spdlog::sink_ptr> sinks{std::make_shared<spdlog::sinks::stderr_color_sink_mt>()};
  if (!cfg.file.empty()) {
    Result<spdlog::sink_ptr> file = open_file_sink(cfg.file);
    if (!file.ok())
      return file.error();
    sinks.push_back(*file);
  }
  return sinks;
}

std::shared_ptr<spdlog::logger> make_stderr_logger(spdlog::level::level_enum level) {
  auto logger = std::make_shared<spdlog::logger>(
      std::string(kLoggerName), std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  configure(*logger, level);
  return logger;
}

// Writes the dropped-message count synchronously through `sinks`.
void report_dropped(const std::vector<spdlog::sink_ptr>& sinks, spdlog::level::level_enum level,
                    std::size_t dropped) {
  spdlog::logger reporter(std::string(kLoggerName), sinks.begin(), sinks.end());
  configure(reporter, level);
  reporter.log(spdlog::source_loc{__FILE__, __LINE__, SPDLOG_FUNCTION}, spdlog::level::warn,
               "{} log message{} dropped: the asynchronous queue was full", dropped,
               dropped == 1 ? "" : "s");
  reporter.flush();
}

}  // namespace

spdlog::level::level_enum to_spdlog(Level level) noexcept {
  switch (level) {
    case Level::kTrace:
      return spdlog::level::trace;
    case Level::kDebug:
      return spdlog::level::debug;
    case Level::kInfo:
      return spdlog::level::info;
    case Level::kWarn:
      return spdlog::level::warn;
    case Level::kError:
      return spdlog::level::err;
    case Level::kOff:
      return spdlog::level::off;
  }
  return spdlog::level::info;
}

Status init(const LoggingConfig& cfg) {
  GICI_RETURN_IF_ERROR(config::validate(cfg, "LoggingConfig"));
  try {
    Result<std::vector<spdlog::sink_ptr>> sinks = make_sinks(cfg);
    if (!sinks.ok())
      return sinks.error();
    shutdown();
    spdlog::init_thread_pool(cfg.async_queue_messages, kWorkerThreads, name_worker_thread);
    auto logger = std::make_shared<spdlog::async_logger>(
        std::string(kLoggerName), sinks->begin(), sinks->end(), spdlog::thread_pool(),
        spdlog::async_overflow_policy::overrun_oldest);
    configure(*logger, to_spdlog(cfg.level));
    spdlog::set_default_logger(std::move(logger));
    return Status::success();
  } catch (const std::exception& e) {
    return make_error(Errc::kInternal, "logging: init failed: {}", e.what());
  }
}

std::uint64_t shutdown() noexcept {
  try {
    std::shared_ptr<spdlog::logger> current = spdlog::default_logger();
    auto async = std::dynamic_pointer_cast<spdlog::async_logger>(current);
    if (async == nullptr) {
      if (current != nullptr)
        current->flush();
      return 0;
    }
    const std::vector<spdlog::sink_ptr> sinks = async->sinks();
    const spdlog::level::level_enum level = async->level();
    std::shared_ptr<spdlog::details::thread_pool> pool = spdlog::thread_pool();
    async->flush();  // queued behind every message already posted
    // Messages are dropped only when posted, and nothing is posted after this.
    const std::size_t dropped = pool != nullptr ? pool->overrun_counter() : 0;
    spdlog::set_default_logger(make_stderr_logger(level));
    spdlog::details::registry::instance().set_tp(nullptr);
    // Last owner of the pool: the worker drains the queue, dropping the
    // references its messages hold to the logger, and is joined. The logger
    // is then released here, on this thread, never on the worker.
    pool.reset();
    async.reset();
    current.reset();
    if (dropped > 0)
      report_dropped(sinks, level, dropped);
    for (const spdlog::sink_ptr& sink : sinks)
      sink->flush();
    return dropped;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "logging: shutdown failed: %s\n", e.what());
    return 0;
  }
}

spdlog::logger& logger() noexcept {
  return *spdlog::default_logger_raw();
}

RateLimitedLog::Admission RateLimitedLog::admit(std::int64_t t_ns) noexcept {
  std::int64_t last = last_pass_t_ns_.load(std::memory_order_relaxed);
  while (true) {
    // Unsigned difference: exact for any t_ns >= last.
    const bool due = last == kNever || t_ns < last || interval_ns_ <= 0 ||
                     static_cast<std::uint64_t>(t_ns) - static_cast<std::uint64_t>(last) >=
                         static_cast<std::uint64_t>(interval_ns_);
    if (!due) {
      suppressed_.fetch_add(1, std::memory_order_relaxed);
      return {};
    }
    if (last_pass_t_ns_.compare_exchange_weak(last, t_ns, std::memory_order_relaxed)) {
      return {true, suppressed_.exchange(0, std::memory_order_relaxed)};
    }
  }
}

void RateLimitedLog::append_suppressed(fmt::basic_memory_buffer<char, 256>& text,
                                       std::uint64_t suppressed) {
  if (suppressed == 0)
    return;
  fmt::format_to(std::back_inserter(text), " ({} similar message{} suppressed)", suppressed,
                 suppressed == 1 ? "" : "s");
}

}  // namespace gici::log
