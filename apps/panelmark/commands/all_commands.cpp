#include "apps/panelmark/commands/commands.h"

namespace pm::cli {

// In the order of a station's work (and of README.md's command reference), as `--help` lists them.
std::vector<Command> allCommands() {
  return {
      makeSimCommand(),
      makeDbCommand(),
      makeCalibrateCommand(),
      makeSetupCommand(),
      makeTrackCommand(),
      makeEvalCommand(),
      makeDetectorsCommand(),
      makeRigCommand(),
      makeDemoCommand(),
  };
}

}  // namespace pm::cli
