// Placeholder until the stage's owner lands its subcommand: registers nothing.
#include "app/commands.hpp"

namespace arfluid::app {

void register_demo(CLI::App&, CommandFn&) {}

}  // namespace arfluid::app

#include <cstdio>
int arfluid::app::run_default_demo() {
  std::puts("arfluid: the demo is not built yet");
  return 1;
}
