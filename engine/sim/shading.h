#pragma once
// How a hit becomes a grey level: Lambert plus a soft, broad Blinn-Phong lobe on dull paint,
// one key light from above, ambient fill, an optional local lamp, a global gain.

#include "engine/sim/ray_scene.h"

namespace pm::sim {

struct Lighting {
  V3 key_direction = V3(0.08f, -0.75f, -0.66f).normalized();  // towards the key light: above, in front
  float key = 1.2f;
  float ambient = 0.25f;
  float gain = 1.0f;             // global lighting change (1 = nominal)
  bool lamp = false;             // local lighting change: a lamp aimed at part of the panel
  V3 lamp_position = V3::Zero();
  float lamp_power = 0.0f;       // key-light units at 1 m
  float exposure = 230.0f;       // radiance -> grey levels
};

// Reflectance change on part of the panel: albedo times `factor` inside a soft disc.
struct ReflectancePatch {
  float u = 0, v = 0, radius = 0.1f;
  float factor = 1.0f;
};

// Grey level (not clamped, before blur and noise) of `hit` seen along `ray`.
float shade(const Hit& hit, const Object& object, const Ray& ray, const Lighting& light,
            const ReflectancePatch& patch);

// Smooth value noise in [-1, 1], a pure function of position.
float valueNoise(const V3& p);

}  // namespace pm::sim
