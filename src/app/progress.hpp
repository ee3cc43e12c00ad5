// Progress lines for long work, drawn on stderr, redrawn in place at most
// four times a second, and only when stderr is a terminal and the work has
// taken over 2 s: short runs and scripts (stderr a file or a pipe) see
// nothing. finish() (or the destructor) clears the line so the summary that
// follows starts clean. The environment variable ARFLUID_PROGRESS_AFTER=S
// changes the 2 s (0: at once; the CLI tests use it to stay short).
//
// Progress counts units: "sim: step 120/1000 (12%), 35.2 steps/s, 25 s left".
// Activity is for work done in a few long steps that cannot report from
// inside (drawing a poster-sized sheet, encoding it as PNG, a calibration
// solve): "markers: encoding board.png as PNG, step 3 of 4, 2.5 s"; a thread
// of its own redraws it while a step runs (started only on a terminal).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace arfluid::app {

class Progress {
 public:
  // `total` <= 0: unknown, no percentage or time left.
  Progress(std::string label, std::string unit, long long total);
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // `detail`, when given, follows the figures ("12 views").
  void update(long long done, const std::string& detail = {});
  void finish();

 private:
  using clock = std::chrono::steady_clock;
  std::string label_, unit_;
  long long total_;
  bool terminal_;
  bool shown_ = false;
  clock::duration after_;
  clock::time_point start_, last_draw_;
};

class Activity {
 public:
  Activity(std::string label, int steps);
  ~Activity() { finish(); }
  Activity(const Activity&) = delete;
  Activity& operator=(const Activity&) = delete;

  // The next step begins: `what` is shown until the following one.
  void step(std::string what);
  void finish();

 private:
  using clock = std::chrono::steady_clock;
  void draw_locked();
  void ticker();
  std::string label_;
  int steps_;
  bool terminal_;
  clock::duration after_;
  clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::string what_;  // guarded by mutex_, as are the three below
  int at_ = 0;
  bool done_ = false, shown_ = false;
  std::thread thread_;
};

}  // namespace arfluid::app
