#include "app/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace arfluid::app {

Progress::Progress(std::string label, std::string unit, long long total)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), terminal_(isatty(STDERR_FILENO) != 0),
      start_(clock::now()), last_draw_(start_) {}

void Progress::update(long long done) {
  if (!terminal_) return;
  const clock::time_point now = clock::now();
  if (now - start_ < std::chrono::seconds(2) || now - last_draw_ < std::chrono::milliseconds(250)) return;
  last_draw_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  const double rate = done / elapsed_s;
  char line[256];
  if (total_ > 0) {
    const double left_s = rate > 0 ? (total_ - done) / rate : 0.0;
    std::snprintf(line, sizeof line, "%s: %s %lld/%lld (%.0f%%), %.1f %ss/s, %.0f s left", label_.c_str(),
                  unit_.c_str(), done, total_, 100.0 * done / total_, rate, unit_.c_str(), left_s);
  } else {
    std::snprintf(line, sizeof line, "%s: %lld %ss, %.1f %ss/s", label_.c_str(), done, unit_.c_str(), rate,
                  unit_.c_str());
  }
  std::fprintf(stderr, "\r%s\033[K", line);
  std::fflush(stderr);
  shown_ = true;
}

void Progress::finish() {
  if (!shown_) return;
  std::fputs("\r\033[K", stderr);
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace arfluid::app
