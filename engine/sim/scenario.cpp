#include "engine/sim/scenario.h"

#include <cmath>
#include <cstdio>
#include <functional>

namespace pm::sim {
namespace {

struct Preset {
  const char* name;
  const char* description;
  std::function<void(ScenarioParameters&)> apply;
};

const std::vector<Preset>& presets() {
  static const std::vector<Preset> list = {
      {"door-clean", "door on a straight conveyor, nothing in the way", [](ScenarioParameters&) {}},
      {"door-robot", "door; the robot arm reaches over the panel mid-sequence",
       [](ScenarioParameters& p) { p.robot = 1; }},
      {"door-people", "door; two people walk between the cameras and the panel",
       [](ScenarioParameters& p) { p.people = 2; }},
      {"door-light", "door; global dimming, a local lamp and a reflectance change",
       [](ScenarioParameters& p) {
         p.lighting_change = 0.7;
         p.reflectance_change = 0.6;
       }},
      {"door-curved", "door on a curved line (15 deg heading change over the travel)",
       [](ScenarioParameters& p) { p.curve_deg = 15; }},
      {"door-rotated", "door; sled rotated 10 deg, panel arrives turned 15 deg and 20 cm closer",
       [](ScenarioParameters& p) {
         p.angle_deg = 10;
         p.yaw_deg = 15;
         p.offset_z_cm = -20;
       }},
      {"fender-people", "fender; two people walk past", [](ScenarioParameters& p) {
         p.panel_type = "fender";
         p.people = 2;
       }},
      {"door-all", "door with everything at once: rotated arrival, curve, robot, people, lighting, "
                   "reflectance change, a dropped and a repeated frame",
       [](ScenarioParameters& p) {
         p.angle_deg = -8;
         p.curve_deg = 6;
         p.yaw_deg = 12;
         p.offset_z_cm = -15;
         p.robot = 1;
         p.people = 2;
         p.lighting_change = 0.6;
         p.reflectance_change = 0.5;
         p.frame_faults = 1;
       }},
  };
  return list;
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15g", v);  // 0.7 prints as 0.7, parses back the same
  return buf;
}

Expected<double> parseNumber(const std::string& key, const std::string& value, double lo, double hi) {
  try {
    size_t used = 0;
    const double v = std::stod(value, &used);
    if (used != value.size() || !std::isfinite(v)) throw std::invalid_argument(value);
    if (v < lo || v > hi)
      return makeError("--set " + key + "=" + value + ": must be between " + fmt(lo) + " and " + fmt(hi));
    return v;
  } catch (const std::exception&) {
    return makeError("--set " + key + "=" + value + ": not a number");
  }
}

struct Key {
  const char* name;
  std::function<Status(ScenarioParameters&, const std::string&, const std::string&)> set;
  std::function<std::string(const ScenarioParameters&)> get;
};

template <class T>
Key numberKey(const char* name, T ScenarioParameters::*field, double lo, double hi) {
  return {name,
          [field, lo, hi](ScenarioParameters& p, const std::string& k, const std::string& v) -> Status {
            auto x = parseNumber(k, v, lo, hi);
            if (!x) return x.error();
            if constexpr (std::is_integral_v<T>) {
              if (*x != std::floor(*x)) return makeError("--set " + k + "=" + v + ": must be a whole number");
              p.*field = static_cast<T>(*x);
            } else {
              p.*field = *x;
            }
            return {};
          },
          [field](const ScenarioParameters& p) { return fmt(static_cast<double>(p.*field)); }};
}

const std::vector<Key>& keys() {
  static const std::vector<Key> list = {
      {"panel.type",
       [](ScenarioParameters& p, const std::string& k, const std::string& v) -> Status {
         if (v != "door" && v != "fender") return makeError("--set " + k + "=" + v + ": must be door or fender");
         p.panel_type = v;
         return {};
       },
       [](const ScenarioParameters& p) { return p.panel_type; }},
      numberKey("conveyor.speed_cm_s", &ScenarioParameters::speed_cm_s, 0.5, 2.2),
      numberKey("conveyor.ramp_s", &ScenarioParameters::ramp_s, 0.0, 20.0),
      numberKey("conveyor.angle_deg", &ScenarioParameters::angle_deg, -30.0, 30.0),
      numberKey("conveyor.curve_deg", &ScenarioParameters::curve_deg, -30.0, 30.0),
      numberKey("panel.yaw_deg", &ScenarioParameters::yaw_deg, -30.0, 30.0),
      numberKey("panel.offset_z_cm", &ScenarioParameters::offset_z_cm, -45.0, 45.0),
      numberKey("fps", &ScenarioParameters::fps, 0.5, 30.0),
      numberKey("occluders.robot", &ScenarioParameters::robot, 0, 1),
      numberKey("occluders.people", &ScenarioParameters::people, 0, 4),
      numberKey("lighting.change", &ScenarioParameters::lighting_change, 0.0, 1.0),
      numberKey("reflectance.change", &ScenarioParameters::reflectance_change, 0.0, 1.0),
      numberKey("noise.sigma", &ScenarioParameters::noise_sigma, 0.0, 10.0),
      numberKey("blur.sigma", &ScenarioParameters::blur_sigma, 0.0, 3.0),
      numberKey("frames.faults", &ScenarioParameters::frame_faults, 0, 1),
  };
  return list;
}

}  // namespace

std::vector<std::string> scenarioNames() {
  std::vector<std::string> out;
  for (const auto& p : presets()) out.push_back(p.name);
  return out;
}

std::string scenarioDescription(const std::string& name) {
  for (const auto& p : presets())
    if (name == p.name) return p.description;
  return "";
}

Expected<ScenarioParameters> scenarioPreset(const std::string& name) {
  for (const auto& p : presets())
    if (name == p.name) {
      ScenarioParameters s;
      p.apply(s);
      return s;
    }
  std::string known;
  for (const auto& n : scenarioNames()) known += (known.empty() ? "" : ", ") + n;
  return makeError("unknown scenario '" + name + "' (known: " + known + ", and calib-* sessions)");
}

Status applySetting(ScenarioParameters& p, const std::string& key, const std::string& value) {
  for (const auto& k : keys())
    if (key == k.name) return k.set(p, key, value);
  std::string known;
  for (const auto& k : keys()) known += (known.empty() ? "" : ", ") + std::string(k.name);
  return makeError("--set " + key + ": unknown key '" + key + "' (known: " + known + ")");
}

std::vector<std::string> settingKeys() {
  std::vector<std::string> out;
  for (const auto& k : keys()) out.push_back(k.name);
  return out;
}

std::map<std::string, std::string> parameterMap(const ScenarioParameters& p) {
  std::map<std::string, std::string> m;
  for (const auto& k : keys()) m[k.name] = k.get(p);
  return m;
}

}  // namespace pm::sim
