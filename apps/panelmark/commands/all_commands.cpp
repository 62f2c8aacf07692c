#include "apps/panelmark/commands/commands.h"

namespace pm::cli {

std::vector<Command> allCommands() {
  return {
      makeRigCommand(),
      makeDemoCommand(),
      makeSimCommand(),
      makeDbCommand(),
      makeTrackCommand(),
      makeEvalCommand(),
      makeSetupCommand(),
      makeDetectorsCommand(),
      makeCalibrateCommand(),
  };
}

}  // namespace pm::cli
