#pragma once
// Scenario parameters of the station simulator and the named presets (`panelmark sim`).
// Every field is one `--set key=value` key; docs/simulator.md lists them with their ranges.

#include <map>
#include <string>
#include <vector>

#include "engine/core/expected.h"

namespace pm::sim {

struct ScenarioParameters {
  std::string panel_type = "door";    // panel.type: door | fender
  double speed_cm_s = 1.5;            // conveyor.speed_cm_s: 0.5 .. 2.2 (SPEC)
  double ramp_s = 4.0;                // conveyor.ramp_s: time to reach the speed (and to stop)
  double angle_deg = 0.0;             // conveyor.angle_deg: sled rotated about Y (thesis 6.3: 0, 10, -15)
  double curve_deg = 0.0;             // conveyor.curve_deg: heading change over the 54 cm (curved line)
  double yaw_deg = 0.0;               // panel.yaw_deg: arrival rotation about the panel's Y vs the init pose
  double offset_z_cm = 0.0;           // panel.offset_z_cm: arrival depth offset vs the init pose
  double fps = 0.5;                   // fps: 0.5 (thesis) .. 30
  int robot = 0;                      // occluders.robot: 0 | 1
  int people = 0;                     // occluders.people: 0 .. 4
  double lighting_change = 0.0;       // lighting.change: 0 .. 1 (global dimming + a local lamp)
  double reflectance_change = 0.0;    // reflectance.change: 0 .. 1 (part of the panel darkens)
  double noise_sigma = 2.0;           // noise.sigma: grey levels at mid-grey, 0 .. 10
  double blur_sigma = 0.7;            // blur.sigma: defocus, pixels, 0 .. 3
  int frame_faults = 0;               // frames.faults: 0 | 1 (one dropped and one repeated frame)
};

std::vector<std::string> scenarioNames();           // the tracking scenarios (not calib-*)
std::string scenarioDescription(const std::string& name);
Expected<ScenarioParameters> scenarioPreset(const std::string& name);

// Applies one key=value; the error names the key and the accepted range.
Status applySetting(ScenarioParameters& p, const std::string& key, const std::string& value);
std::vector<std::string> settingKeys();
// Every key with its value, as written to station.json "parameters".
std::map<std::string, std::string> parameterMap(const ScenarioParameters& p);

}  // namespace pm::sim
