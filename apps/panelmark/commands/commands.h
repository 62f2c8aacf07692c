#pragma once
// One factory per subcommand; each lives in its own file next to this one.

#include "apps/panelmark/cli.h"

namespace pm::cli {

Command makeRigCommand();
Command makeDemoCommand();
Command makeSimCommand();
Command makeDbCommand();
Command makeTrackCommand();
Command makeEvalCommand();
Command makeSetupCommand();
Command makeDetectorsCommand();
Command makeCalibrateCommand();

// All top-level subcommands, in the order --help lists them.
std::vector<Command> allCommands();

}  // namespace pm::cli
