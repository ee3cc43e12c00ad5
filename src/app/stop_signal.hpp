// SIGINT and SIGTERM, one mechanism for every command.
//
// install_stop_handlers() (main, first thing): by default a signal ends the
// process at once, after removing every temporary file in flight
// (runtime/atomic_file.hpp), so no half-written file is left anywhere. A long
// command that can stop between units of work (a step, a frame) holds a
// StopPolling while it runs: then the first signal only makes
// stop_requested() true, the command finishes the unit in hand, closes its
// files and says how far it got; a second signal ends the process as above.
#pragma once

namespace arfluid::app {

void install_stop_handlers();

class StopPolling {
 public:
  StopPolling();
  ~StopPolling();
  StopPolling(const StopPolling&) = delete;
  StopPolling& operator=(const StopPolling&) = delete;
};

bool stop_requested();
// "SIGINT" or "SIGTERM" once one came, else "".
const char* stop_signal_name();
// The exit status of a batch command stopped by the signal: 128 + its number.
int stopped_exit_code();

}  // namespace arfluid::app
