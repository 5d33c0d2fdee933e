// A progress line on stderr for a command that can run long.
//
// Quiet for the command's first two seconds (most runs are done by then); after that the step
// under way, how far it is where it is counted, and the seconds it has taken: once a second on a
// terminal (one line, rewritten in place and erased when the step ends) or every ten seconds in a
// log (a line each). A thread of its own prints it, so a step that counts nothing still shows that
// the command is alive. The environment variable REGARD_PROGRESS changes when it speaks: `off`
// never, `all` every step at its start and its end at once (the end with its final count), in a
// log's style — for scripts that want a record, and for tests.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace regard::app {

class ProgressLine {
 public:
  enum class Unit : std::uint8_t { kCount, kBytes };
  ProgressLine();
  ~ProgressLine();  // ends the last step
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Starts a step ("baking 172 events"), counted out of `total` (0: not counted); ends the one before.
  void Step(const std::string& what, std::uint64_t total = 0, Unit unit = Unit::kCount);
  // Adds to the step's count; from any thread.
  void Add(std::uint64_t n) { done_.fetch_add(n, std::memory_order_relaxed); }
  // Sets the count and the total (a reader's bytes of its estimate); from any thread.
  void Set(std::uint64_t done, std::uint64_t total) {
    done_.store(done, std::memory_order_relaxed);
    total_.store(total, std::memory_order_relaxed);
  }
  // Ends the step under way (a line on a terminal is erased), so that results can follow on stdout.
  void End();
  // Ends the step of the progress line alive now, if any: for what prints a message (an error, a
  // warning) wherever it is called from.
  static void EndCurrent();
  // Add as a callback, for a library's progress hook (Baker::SetProgress).
  std::function<void(std::size_t)> Adder() {
    return [this](std::size_t n) { Add(n); };
  }

 private:
  enum class Mode : std::uint8_t { kOff, kDefault, kAll };
  using Clock = std::chrono::steady_clock;
  void Run();
  void PrintLocked(Clock::time_point now, bool final);  // mutex_ held
  std::string LineLocked(Clock::time_point now, bool final) const;

  Mode mode_ = Mode::kDefault;
  bool tty_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false, showing_ = false;  // showing_: a terminal line is on screen
  std::string what_;
  Unit unit_ = Unit::kCount;
  std::atomic<std::uint64_t> done_{0}, total_{0};
  Clock::time_point start_ = Clock::now(), step_start_ = start_, last_print_ = start_;
  std::thread thread_;
  static std::atomic<ProgressLine*> current_;  // the line alive now (a command has one)
};

// The line `regard run` redraws on a terminal: each stage's count ("events 3/6"), a bar of the
// stages' work done, the time so far and an estimate of what is left — cut to `width` columns.
struct StageCount {
  std::string name;
  std::size_t done = 0, total = 0;
};
std::string StagesLine(const std::vector<StageCount>& stages, double elapsed_s, int width);
// The columns of the terminal on file descriptor `fd` (else $COLUMNS, else 80).
int TerminalColumns(int fd);

}  // namespace regard::app
