#include "app/commands/commands.h"

#include "app/commands/calibrate.h"
#include "app/commands/convert.h"
#include "app/commands/evaluate.h"
#include "app/commands/inspect.h"
#include "app/commands/simulate.h"
#include "app/commands/track.h"

namespace skeltrack {

const std::vector<AddCommandFn>& AllCommands() {
  static const std::vector<AddCommandFn> commands = {
      AddInspectCommand,  AddConvertCommand,  AddTrackCommand,
      AddSimulateCommand, AddEvaluateCommand, AddCalibrateCommand,
  };
  return commands;
}

}  // namespace skeltrack
