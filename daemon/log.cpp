#include "daemon/log.hpp"

#include <spdlog/async.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>

namespace att::daemon {

namespace {

// "<N>" syslog priority for the journal's stderr parser (sd-daemon(3)).
class JournalPriority : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    int p = 6;
    switch (msg.level) {
      case spdlog::level::trace:
      case spdlog::level::debug: p = 7; break;
      case spdlog::level::info: p = 6; break;
      case spdlog::level::warn: p = 4; break;
      case spdlog::level::err: p = 3; break;
      case spdlog::level::critical: p = 2; break;
      default: p = 6;
    }
    const char s[4] = {'<', static_cast<char>('0' + p), '>', '\0'};
    dest.append(s, s + 3);
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<JournalPriority>(); }
};

}  // namespace

bool stderr_is_journal() {
  const char* js = std::getenv("JOURNAL_STREAM");
  if (!js) return false;
  unsigned long long dev = 0, ino = 0;
  if (std::sscanf(js, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (::fstat(2, &st) != 0) return false;
  return st.st_dev == dev && st.st_ino == ino;
}

void init_logging(const std::string& level, bool force_journal) {
  if (spdlog::get("attentiond")) {
    spdlog::set_level(spdlog::level::from_str(level));
    return;
  }
  spdlog::init_thread_pool(8192, 1);
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::async_logger>("attentiond", sink, spdlog::thread_pool(),
                                                       spdlog::async_overflow_policy::overrun_oldest);
  auto f = std::make_unique<spdlog::pattern_formatter>();
  if (force_journal || stderr_is_journal()) {
    f->add_flag<JournalPriority>('*').set_pattern("%*%v");
  } else {
    f->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%-5l%$ %v");
  }
  logger->set_formatter(std::move(f));
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
}

void shutdown_logging() {
  if (auto l = spdlog::get("attentiond")) l->flush();
  spdlog::shutdown();
}

}  // namespace att::daemon
