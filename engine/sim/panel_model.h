#pragma once
// The two simulated panel types as geometry: a height field over the panel's (u, v) plane,
// meshed on a grid whose lines pass through every feature edge, so the MFs are exact mesh
// vertices (physical corners, not rounded). Panel model frame: origin at the centre of the
// skin, X along the panel's length (the conveyor direction at the nominal pose), Y down, Z into
// the panel (away from the cameras); the painted skin faces -Z.

#include <memory>
#include <string>
#include <vector>

#include "engine/geometry/types.h"
#include "engine/sim/ray_scene.h"

namespace pm::sim {

// Mesh triangle regions (they also drive where the renderer anti-aliases).
enum PanelRegion : int { kSkin = 1, kOuterFrame = 2, kInnerFrame = 3, kHandlePocket = 4, kHandleBar = 5, kDing = 6 };

struct Ding {
  Vec2 centre;      // (u, v) metres
  double width;     // diameter, metres
  double depth;     // metres, into the panel
};

struct PanelModel {
  std::string type;                    // "door" | "fender"
  std::vector<std::string> mf_names;
  Points3 mf;                          // MFs in the model frame, click order
  std::vector<Ding> dings;
  std::vector<Points3> defects;        // points sampled on each ding surface, model frame
  std::shared_ptr<const Mesh> mesh;    // with the outline/holes cut-out test
  Vec2 half_size;                      // bounding rectangle of the outline
  Vec2 reflectance_patch{0.0, 0.0};    // centre of the patch whose reflectance changes
  double reflectance_radius = 0.12;

  // The surface depth z at (u, v) (model frame), including features and dings.
  double height(double u, double v) const;
  // True where the sheet exists (inside the outline, outside holes).
  bool present(double u, double v) const;

  // Internal description (filled by makePanel).
  // A bevelled ring: inside the rectangle the surface drops by `drop` over a band of `width`
  // (a flange sloping into the panel, or out of it when drop < 0), then stays flat. The band's
  // sides meet at mitred creases, so its outer corners are sharp physical corners.
  struct Ring {
    double x0, y0, x1, y1;  // outer rectangle in (u, v)
    double width;           // band width, metres
    double drop;            // + = into the panel, - = raised
    int region;
  };
  std::vector<Ring> rings;             // nested rings add up
  std::vector<Vec2> outline;           // polygon (u, v)
  struct Circle { Vec2 c; double r; };
  std::vector<Circle> bites;           // removed from the outline (wheel arch)
  std::vector<Circle> holes;           // round holes
  double curvature_u = 0, curvature_v = 0;  // skin z = cu u^2 / 2 + cv v^2 / 2
  int regionAt(double u, double v) const;
};

// Builds "door" or "fender"; throws nothing, `type` is validated by the scenario parser.
PanelModel makePanel(const std::string& type);

// The panel as the station simulator renders it (object id 1, its grey primer) at `pose` (model
// -> CamR).
Object panelObject(const PanelModel& m, const RigidTransform& pose);

}  // namespace pm::sim
