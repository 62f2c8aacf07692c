#include "engine/sim/shading.h"

#include <cmath>

#include "engine/sim/hash_rng.h"

namespace pm::sim {
namespace {

float lattice(int x, int y, int z) {
  const uint64_t h = hashKey(static_cast<uint64_t>(static_cast<int64_t>(x)), static_cast<uint64_t>(static_cast<int64_t>(y)),
                             static_cast<uint64_t>(static_cast<int64_t>(z)), 0x7E57ull);
  return static_cast<float>(h >> 40) * (2.0f / 16777216.0f) - 1.0f;
}

float smooth(float t) { return t * t * (3.0f - 2.0f * t); }

}  // namespace

float valueNoise(const V3& p) {
  const float fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const int x = static_cast<int>(fx), y = static_cast<int>(fy), z = static_cast<int>(fz);
  const float tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
  const float c00 = lerp(lattice(x, y, z), lattice(x + 1, y, z), tx);
  const float c10 = lerp(lattice(x, y + 1, z), lattice(x + 1, y + 1, z), tx);
  const float c01 = lerp(lattice(x, y, z + 1), lattice(x + 1, y, z + 1), tx);
  const float c11 = lerp(lattice(x, y + 1, z + 1), lattice(x + 1, y + 1, z + 1), tx);
  return lerp(lerp(c00, c10, ty), lerp(c01, c11, ty), tz);
}

float shade(const Hit& hit, const Object& object, const Ray& ray, const Lighting& light,
            const ReflectancePatch& patch) {
  const Material& m = object.material;
  float albedo = m.albedo;
  if (m.texture == Texture::Noise) {
    const V3 q = hit.p_world / m.texture_scale;
    albedo *= 1.0f + m.texture_amplitude * (0.65f * valueNoise(q) + 0.35f * valueNoise(q * 3.1f + V3(7, 3, 1)));
  } else if (m.texture == Texture::Stripes) {
    const float s = std::sin(6.2831853f * hit.p_world.x() / m.texture_scale);
    albedo *= 1.0f + m.texture_amplitude * (s > 0.6f ? 1.0f : (s < -0.6f ? -1.0f : 0.0f));
  }
  if (object.category == Category::Panel && patch.factor != 1.0f) {
    const float du = hit.p_local.x() - patch.u, dv = hit.p_local.y() - patch.v;
    const float r = std::sqrt(du * du + dv * dv) / patch.radius;
    if (r < 1.0f) albedo *= 1.0f + (patch.factor - 1.0f) * smooth(1.0f - r);
  }
  const V3 n = hit.n_world;
  const V3 view = -ray.d.normalized();
  float diffuse = light.ambient + light.key * std::max(0.0f, n.dot(light.key_direction));
  float spec = 0.0f;
  if (m.specular > 0) {
    const V3 h = (light.key_direction + view).normalized();
    spec = m.specular * light.key * std::pow(std::max(0.0f, n.dot(h)), m.shininess);
  }
  if (light.lamp) {
    const V3 to_lamp = light.lamp_position - hit.p_world;
    const float d2 = to_lamp.squaredNorm();
    const V3 l = to_lamp / std::sqrt(d2);
    const float lambert = std::max(0.0f, n.dot(l));
    diffuse += light.lamp_power * lambert / d2;
    if (m.specular > 0) {
      const V3 h = (l + view).normalized();
      spec += m.specular * light.lamp_power / d2 * std::pow(std::max(0.0f, n.dot(h)), m.shininess);
    }
  }
  return light.gain * light.exposure * (albedo * diffuse + spec);
}

}  // namespace pm::sim
