#include "app/stop_signal.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>

#include "runtime/atomic_file.hpp"

namespace arfluid::app {

namespace {

std::atomic<int> g_signal{0};
std::atomic<int> g_polling{0};
std::atomic<const char*> g_note{nullptr};
bool g_stderr_terminal = false;  // set before the handlers are installed

// Async-signal-safe; nothing to do about a failed write.
void say(const char* text) {
  const ssize_t written = write(STDERR_FILENO, text, std::strlen(text));
  (void)written;
}

extern "C" void on_stop_signal(int sig) {
  if (g_polling.load() > 0 && g_signal.exchange(sig) == 0) {
    if (const char* note = g_note.load(); note != nullptr) {
      if (g_stderr_terminal) say("\r\033[K");  // off a progress line
      say(note);
    }
    return;
  }
  remove_temp_files_in_flight();
  if (g_stderr_terminal) say("\r\033[K");  // off a progress line
  say(sig == SIGINT    ? "arfluid: ended by SIGINT; the files it was writing are removed, those it had finished are whole\n"
      : sig == SIGTERM ? "arfluid: ended by SIGTERM; the files it was writing are removed, those it had finished are whole\n"
                       : "arfluid: ended by SIGHUP; the files it was writing are removed, those it had finished are whole\n");
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
  raise(sig);
}

}  // namespace

void install_stop_handlers() {
  g_stderr_terminal = isatty(STDERR_FILENO) != 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
}

StopPolling::StopPolling(const char* note) {
  g_note.store(note);
  g_polling.fetch_add(1);
}
StopPolling::~StopPolling() {
  g_polling.fetch_sub(1);
  g_note.store(nullptr);
}

bool stop_requested() { return g_signal.load() != 0; }

const char* stop_signal_name() {
  switch (g_signal.load()) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "";
  }
}

int stopped_exit_code() { return 128 + g_signal.load(); }

int report_stopped(const char* command, const std::string& how_far) {
  std::fflush(stdout);
  std::fprintf(stderr, "arfluid: %s: stopped by %s after %s\n", command, stop_signal_name(), how_far.c_str());
  return stopped_exit_code();
}

}  // namespace arfluid::app
