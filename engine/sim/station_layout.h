#pragma once
// Where things are in the simulated station (CamR coordinates, metres, Y down): the static
// clutter behind the line, the conveyor's motion and the panel pose it produces, the robot arm
// and the people walking past.

#include <vector>

#include "engine/geometry/types.h"
#include "engine/sim/hash_rng.h"
#include "engine/sim/ray_scene.h"
#include "engine/sim/scenario.h"

namespace pm::sim {

inline constexpr double kTravel = 0.54;        // conveyor travel, metres (SPEC)
inline constexpr double kInitTravel = 0.27;    // the init position is mid-travel
inline constexpr double kLineDepth = 3.1;      // panel centre at the init pose, CamR Z
inline constexpr double kFloorY = 1.3;         // floor, CamR Y (cameras 1.3 m above it)

// Static scene behind and below the line: back wall, floor, shelves with boxes, pillars, the
// conveyor rail. `depth_scale` compresses it for the closer SLS station. Object ids from 1000.
std::vector<Object> stationBackground(double depth_scale);

// Trapezoidal speed profile: ramp-up, constant speed, ramp-down over kTravel.
struct ConveyorProfile {
  double speed = 0.015;  // m/s
  double ramp = 4.0;     // s
  double duration() const;
  double travelAt(double t) const;   // 0 .. kTravel
  double timeAt(double s) const;     // inverse of travelAt
};

// The initialization pose (panel model -> CamR): centred between the views, mid-travel.
RigidTransform initPanelPose();
// Pose at conveyor travel s with the scenario's sled angle, curve and arrival offsets; equals
// initPanelPose() at s = kInitTravel when angle, curve, yaw and offset are all zero.
RigidTransform panelPoseAt(const ScenarioParameters& p, double s);

// A five-axis arm of boxes and joint spheres standing on the floor downstream of the line and
// in front of it. `phase` in [0, 1] walks the tool from its parking pose over the panel and back.
struct RobotArm {
  RigidTransform base_to_camR;       // robot base frame: Z up, X towards the line (-X of CamR)
  std::vector<Object> objectsAt(double phase, Vec3* tcp = nullptr) const;
};
RobotArm stationRobot();

// One person crossing the view parallel to the line, between the cameras and the panel.
struct Walker {
  double depth = 2.0;        // CamR Z of the walking line
  double speed = 1.1;        // m/s, signed: + walks towards +X
  double cross_time = 0.0;   // time at which the person is at x = cross_x
  double cross_x = 0.0;
  double height = 1.75;
  float shirt = 0.4f, trousers = 0.2f;
  int id = 0;
};
std::vector<Walker> makeWalkers(int count, double duration, double fps, uint64_t seed);
std::vector<Object> walkerObjects(const Walker& w, double t);

}  // namespace pm::sim
