// panelmark: the headless front end. Every subcommand calls engine/db controllers; the GUI
// calls the same controllers.

#include <iostream>
#include <string>
#include <vector>

#include "apps/panelmark/cli.h"
#include "apps/panelmark/commands/commands.h"
#include "engine/core/version.h"

int main(int argc, char** argv) {
  using namespace pm::cli;
  const std::vector<std::string> args(argv, argv + argc);
  if (args.size() == 2 && args[1] == "--version") {
    std::cout << "panelmark " << pm::kVersion << "\n";
    return kExitOk;
  }
  Command root;
  root.name = "panelmark";
  root.summary =
      "Panelmark: stereo tracking of car body panels and robotic marking of their defects.";
  // Handled above (only as the sole argument); listed so that --help shows it with --help.
  root.options = {{"version", "", "print the version and exit"}};
  root.subcommands = allCommands();
  if (args.size() == 1) {
    std::cerr << helpText(root, "panelmark");
    return kExitUsage;
  }
  return dispatch(root, "panelmark", args, 1);
}
