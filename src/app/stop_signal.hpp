// SIGINT and SIGTERM, one mechanism for every command.
//
// install_stop_handlers() (main, first thing): by default a signal ends the
// process at once, after removing every temporary file in flight
// (runtime/atomic_file.hpp), so no half-written file is left anywhere, and
// saying so on stderr ("arfluid: ended by SIGINT; the files it was writing
// are removed, those it had finished are whole"). A long
// command that can stop between units of work (a step, a frame) holds a
// StopPolling while it runs: then the first signal only makes
// stop_requested() true, the command finishes the unit in hand, closes its
// files and says how far it got; a second signal ends the process as above.
// Where the unit in hand can take a while (a benchmark's run), StopPolling's
// `note` is printed on stderr as the first signal comes ("stopping after the
// run in hand; Ctrl-C again ends at once"), so nobody waits in silence.
#pragma once

#include <string>

namespace arfluid::app {

void install_stop_handlers();

class StopPolling {
 public:
  // `note`, when given, must outlive the object (a string literal).
  explicit StopPolling(const char* note = nullptr);
  ~StopPolling();
  StopPolling(const StopPolling&) = delete;
  StopPolling& operator=(const StopPolling&) = delete;
};

bool stop_requested();
// "SIGINT" or "SIGTERM" once one came, else "".
const char* stop_signal_name();
// The exit status of a batch command stopped by the signal: 128 + its number.
int stopped_exit_code();
// A batch command (a benchmark, the stress) stopped by the signal: flushes what
// it printed on stdout, says on stderr "arfluid: COMMAND: stopped by SIGINT
// after HOW_FAR" and returns stopped_exit_code().
int report_stopped(const char* command, const std::string& how_far);

}  // namespace arfluid::app
