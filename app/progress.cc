#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace regard::app {

std::atomic<ProgressLine*> ProgressLine::current_{nullptr};

void ProgressLine::EndCurrent() {
  if (ProgressLine* line = current_.load()) line->End();
}

ProgressLine::ProgressLine() {
  current_.store(this);
  const char* env = std::getenv("REGARD_PROGRESS");
  if (env && std::strcmp(env, "off") == 0) mode_ = Mode::kOff;
  if (env && std::strcmp(env, "all") == 0) mode_ = Mode::kAll;
  tty_ = mode_ == Mode::kDefault && ::isatty(2) != 0;
  if (mode_ != Mode::kOff) thread_ = std::thread([this] { Run(); });
}

ProgressLine::~ProgressLine() {
  ProgressLine* self = this;
  current_.compare_exchange_strong(self, nullptr);
  End();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ProgressLine::Step(const std::string& what, std::uint64_t total, Unit unit) {
  End();
  const std::lock_guard<std::mutex> lock(mutex_);
  what_ = what;
  unit_ = unit;
  done_.store(0, std::memory_order_relaxed);
  total_.store(total, std::memory_order_relaxed);
  step_start_ = Clock::now();
  last_print_ = Clock::time_point{};
  if (mode_ == Mode::kAll) {
    std::fprintf(stderr, "%s\n", what_.c_str());
    last_print_ = step_start_;
  }
}

void ProgressLine::End() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (what_.empty()) return;
  if (mode_ == Mode::kAll) PrintLocked(Clock::now(), true);
  if (showing_) std::fputs("\r\033[K", stderr), std::fflush(stderr);
  showing_ = false;
  what_.clear();
}

std::string ProgressLine::LineLocked(Clock::time_point now, bool final) const {
  const std::uint64_t done = done_.load(std::memory_order_relaxed), total = total_.load(std::memory_order_relaxed);
  const double seconds = std::chrono::duration<double>(now - step_start_).count();
  char buf[160];
  if (total == 0) {
    std::snprintf(buf, sizeof buf, ": %.1f s", seconds);
  } else {
    // An estimate (a compressed file's size) can fall short: 99 % until the step is done.
    const double share = std::min(final ? 1.0 : 0.99, static_cast<double>(done) / static_cast<double>(total));
    if (unit_ == Unit::kBytes)
      std::snprintf(buf, sizeof buf, ": %.0f MB of about %.0f MB (%.0f %%), %.1f s", static_cast<double>(done) / 1e6,
                    static_cast<double>(std::max(done, total)) / 1e6, 100.0 * share, seconds);
    else
      std::snprintf(buf, sizeof buf, ": %llu of %llu (%.0f %%), %.1f s", static_cast<unsigned long long>(done),
                    static_cast<unsigned long long>(total), 100.0 * share, seconds);
  }
  return what_ + buf;
}

void ProgressLine::PrintLocked(Clock::time_point now, bool final) {
  const std::string line = LineLocked(now, final) + (final ? ", done" : "");
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
    showing_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
  last_print_ = now;
}

void ProgressLine::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto every = std::chrono::seconds(tty_ ? 1 : 10);
  while (!stop_) {
    wake_.wait_for(lock, std::chrono::milliseconds(250));
    if (stop_ || what_.empty()) continue;
    const Clock::time_point now = Clock::now();
    // Quiet for the command's first two seconds and a step's first second; then at the pace above.
    if (mode_ == Mode::kDefault &&
        (now - start_ < std::chrono::seconds(2) || now - step_start_ < std::chrono::seconds(1)))
      continue;
    if (last_print_ != Clock::time_point{} && now - last_print_ < every) continue;
    PrintLocked(now, false);
  }
}

}  // namespace regard::app
