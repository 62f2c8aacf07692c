// panelmark rig: inspect, validate and write stereo calibration files.

#include <iostream>

#include "apps/panelmark/commands/commands.h"
#include "apps/panelmark/json_output.h"
#include "engine/geometry/rig_file.h"
#include "engine/station/default_rigs.h"

namespace pm::cli {
namespace {

nlohmann::json rigSummary(const StereoRig& rig) {
  nlohmann::json j;
  j["name"] = rig.name;
  j["baseline_m"] = rig.baseline();
  j["left"] = {{"width", rig.left.width}, {"height", rig.left.height},
               {"fx", rig.left.K(0, 0)}, {"fy", rig.left.K(1, 1)}};
  j["right"] = {{"width", rig.right.width}, {"height", rig.right.height},
                {"fx", rig.right.K(0, 0)}, {"fy", rig.right.K(1, 1)}};
  j["vergence_deg"] = rotationAngle(rig.right_to_left.R) * 180.0 / M_PI;
  j["F"] = toJson(rig.fundamental());
  return j;
}

int runCheck(const Args& a) {
  const std::string path = a.positionals().at(0);
  auto rig = readRigFile(path);
  if (!rig) return fail(rig.message());
  const auto j = rigSummary(*rig);
  std::cout << path << ": valid stereo rig '" << rig->name << "', "
            << rig->left.width << "x" << rig->left.height << " / " << rig->right.width << "x"
            << rig->right.height << ", baseline " << rig->baseline() * 100.0 << " cm, vergence "
            << j["vergence_deg"].get<double>() << " deg\n";
  if (a.has("json"))
    if (auto s = writeJsonFile(j, a.get("json")); !s) return fail(s.message());
  return kExitOk;
}

int runDefault(const Args& a) {
  const std::string which = a.get("which");
  StereoRig rig;
  if (which == "sspme") rig = defaultSspmeRig();
  else if (which == "sls") rig = defaultSlsRig();
  else return usageError("panelmark rig default", "--which must be sspme or sls, not '" + which + "'");
  if (auto s = writeRigFile(rig, a.get("out")); !s) return fail(s.message());
  std::cout << "wrote the default " << which << " rig to " << a.get("out") << "\n";
  return kExitOk;
}

}  // namespace

Command makeRigCommand() {
  Command check{.name = "check",
                .summary = "Validate a stereo calibration file and print its geometry.",
                .positional_usage = "FILE",
                .min_positionals = 1,
                .max_positionals = 1,
                .options = {{"json", "FILE", "write the rig summary (baseline, F, ...) as JSON"}},
                .run = runCheck};
  Command def{.name = "default",
              .summary = "Write one of the embedded default station's rigs.",
              .options = {{"which", "NAME", "sspme or sls", false, false, "sspme"},
                          {"out", "FILE", "calibration file to write", false, true}},
              .run = runDefault};
  return Command{.name = "rig",
                 .summary = "Stereo calibration files: check, default.",
                 .subcommands = {check, def}};
}

}  // namespace pm::cli
