// Placeholder until the stage's owner lands its subcommand: registers nothing.
#include "app/commands.hpp"

namespace arfluid::app {

void register_mesh(CLI::App&, CommandFn&) {}

}  // namespace arfluid::app
