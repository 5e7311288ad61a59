#include "app/commands/commands.h"

namespace skeltrack {

const std::vector<AddCommandFn>& AllCommands() {
  static const std::vector<AddCommandFn> commands = {};
  return commands;
}

}  // namespace skeltrack
