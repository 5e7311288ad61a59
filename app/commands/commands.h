#pragma once

#include <vector>

#include "app/commands/command.h"

namespace skeltrack {

// Every subcommand of the `skeltrack` CLI, in the order `--help` lists them.
// Each is declared in its own header (app/commands/<name>.h).
const std::vector<AddCommandFn>& AllCommands();

}  // namespace skeltrack
