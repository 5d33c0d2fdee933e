#include "progress.h"

#include <sys/ioctl.h>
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
  const std::uint64_t done = done_.load(std::memory_order_relaxed),
                      total = total_.load(std::memory_order_relaxed);
  const double seconds = std::chrono::duration<double>(now - step_start_).count();
  char buf[160];
  if (total == 0) {
    std::snprintf(buf, sizeof buf, ": %.1f s", seconds);
  } else {
    // An estimate (a compressed file's size) can fall short: 99 % until the step is done.
    const double share = std::min(final ? 1.0 : 0.99, static_cast<double>(done) / static_cast<double>(total));
    if (unit_ == Unit::kBytes)
      std::snprintf(buf, sizeof buf, ": %.0f MB of about %.0f MB (%.0f %%), %.1f s",
                    static_cast<double>(done) / 1e6, static_cast<double>(std::max(done, total)) / 1e6,
                    100.0 * share, seconds);
    else
      std::snprintf(buf, sizeof buf, ": %llu of %llu (%.0f %%), %.1f s",
                    static_cast<unsigned long long>(done), static_cast<unsigned long long>(total),
                    100.0 * share, seconds);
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

std::string StagesLine(const std::vector<StageCount>& stages, double elapsed_s, int width) {
  std::size_t done = 0, total = 0;
  std::string counts;  // the stages not yet done, or the last one when all are
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const StageCount& s = stages[k];
    if (s.total == 0) continue;
    done += std::min(s.done, s.total), total += s.total;
    const bool later = std::any_of(stages.begin() + static_cast<std::ptrdiff_t>(k) + 1, stages.end(),
                                   [](const StageCount& t) { return t.total > 0; });
    if (s.done >= s.total && later) continue;
    counts +=
        (counts.empty() ? "" : " ") + s.name + " " + std::to_string(s.done) + "/" + std::to_string(s.total);
  }
  char time[64];
  if (done > 0 && done < total && elapsed_s >= 2) {
    const double left = elapsed_s * static_cast<double>(total - done) / static_cast<double>(done);
    std::snprintf(time, sizeof time, " %.0f s, ~%.0f s left", elapsed_s, std::max(1.0, left));
  } else {
    std::snprintf(time, sizeof time, " %.0f s", elapsed_s);
  }
  // The bar takes what the counts and the time leave, 10 to 30 columns; then the line is cut.
  const int room = width - 1 - static_cast<int>(counts.size() + std::strlen(time)) - 3;
  std::string line = counts;
  if (room >= 10 && total > 0) {
    const int bar = std::min(30, room);
    const auto fill = static_cast<std::size_t>(static_cast<std::size_t>(bar) * done / total);
    line += " [" + std::string(fill, '#') + std::string(static_cast<std::size_t>(bar) - fill, '.') + "]";
  }
  line += time;
  if (width > 1 && static_cast<int>(line.size()) > width - 1)
    line.resize(static_cast<std::size_t>(width - 1));
  return line;
}

int TerminalColumns(int fd) {
  winsize w{};
  if (::ioctl(fd, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return w.ws_col;
  if (const char* c = std::getenv("COLUMNS")) {
    const int n = std::atoi(c);
    if (n > 0) return n;
  }
  return 80;
}

}  // namespace regard::app
