#include "app/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace arfluid::app {

namespace {

// ARFLUID_PROGRESS_AFTER (seconds, 0 to 3600), else 2 s.
std::chrono::steady_clock::duration progress_after() {
  double s = 2.0;
  if (const char* env = std::getenv("ARFLUID_PROGRESS_AFTER"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (*end == '\0' && v >= 0 && v <= 3600) s = v;
  }
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

void draw(const char* line) {
  std::fprintf(stderr, "\r%s\033[K", line);
  std::fflush(stderr);
}

void clear() {
  std::fputs("\r\033[K", stderr);
  std::fflush(stderr);
}

}  // namespace

Progress::Progress(std::string label, std::string unit, long long total)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), terminal_(isatty(STDERR_FILENO) != 0),
      after_(progress_after()), start_(clock::now()), last_draw_(start_) {}

void Progress::update(long long done, const std::string& detail) {
  if (!terminal_) return;
  const clock::time_point now = clock::now();
  // Cleared by finish() (to print a line of output), it is drawn again at once.
  if (now - start_ < after_ || (shown_ && now - last_draw_ < std::chrono::milliseconds(250))) return;
  last_draw_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  const double rate = done / elapsed_s;
  const std::string tail = detail.empty() ? std::string() : ", " + detail;
  char line[320];
  if (total_ > 0) {
    const double left_s = rate > 0 ? (total_ - done) / rate : 0.0;
    std::snprintf(line, sizeof line, "%s: %s %lld/%lld (%.0f%%), %.1f %ss/s, %.0f s left%s", label_.c_str(),
                  unit_.c_str(), done, total_, 100.0 * done / total_, rate, unit_.c_str(), left_s, tail.c_str());
  } else {
    std::snprintf(line, sizeof line, "%s: %lld %ss, %.1f %ss/s%s", label_.c_str(), done, unit_.c_str(), rate,
                  unit_.c_str(), tail.c_str());
  }
  draw(line);
  shown_ = true;
}

void Progress::finish() {
  if (!shown_) return;
  clear();
  shown_ = false;
}

Activity::Activity(std::string label, int steps)
    : label_(std::move(label)), steps_(steps), terminal_(isatty(STDERR_FILENO) != 0), after_(progress_after()),
      start_(clock::now()) {
  if (terminal_) thread_ = std::thread([this] { ticker(); });
}

void Activity::step(std::string what) {
  if (!terminal_) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  what_ = std::move(what);
  ++at_;
  draw_locked();
}

void Activity::draw_locked() {
  if (done_ || at_ == 0) return;
  const clock::time_point now = clock::now();
  if (now - start_ < after_) return;
  char line[320];
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  if (steps_ > 1) {
    std::snprintf(line, sizeof line, "%s: %s, step %d of %d, %.1f s", label_.c_str(), what_.c_str(), at_, steps_,
                  elapsed_s);
  } else {
    std::snprintf(line, sizeof line, "%s: %s, %.1f s", label_.c_str(), what_.c_str(), elapsed_s);
  }
  draw(line);
  shown_ = true;
}

void Activity::ticker() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!done_) {
    wake_.wait_for(lock, std::chrono::milliseconds(250));
    draw_locked();
  }
}

void Activity::finish() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (done_) return;
    done_ = true;
    if (shown_) clear();
    shown_ = false;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

}  // namespace arfluid::app
