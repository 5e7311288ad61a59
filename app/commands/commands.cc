#include "app/commands/commands.h"

#include "app/commands/track.h"

namespace skeltrack {

const std::vector<AddCommandFn>& AllCommands() {
  static const std::vector<AddCommandFn> commands = {
      AddTrackCommand,
  };
  return commands;
}

}  // namespace skeltrack
