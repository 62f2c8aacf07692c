#pragma once
// Counter-based random numbers: every value is a pure function of (seed, stream, counters), so
// a render is byte-identical whatever the thread count or the order pixels are visited in.

#include <cmath>
#include <cstdint>

namespace pm::sim {

// SplitMix64 finaliser: a strong 64-bit mixer.
inline uint64_t mix64(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

inline uint64_t hashKey(uint64_t a, uint64_t b = 0, uint64_t c = 0, uint64_t d = 0) {
  return mix64(mix64(mix64(mix64(a) ^ b) ^ c) ^ d);
}

// Uniform in [0, 1) from a key.
inline double uniform01(uint64_t key) { return static_cast<double>(mix64(key) >> 11) * 0x1.0p-53; }

// Standard normal from a key (Box-Muller on two derived uniforms).
inline double gaussian(uint64_t key) {
  const double u1 = 1.0 - uniform01(key ^ 0x5851F42D4C957F2Dull);  // (0, 1]
  const double u2 = uniform01(key + 0x14057B7EF767814Full);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// A small sequential generator for scene set-up (clicks, people, robot timing), seeded once.
class SeededStream {
 public:
  SeededStream(uint64_t seed, uint64_t stream) : key_(hashKey(seed, stream)) {}
  double uniform() { return uniform01(key_ + counter_++); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() { return gaussian(key_ + 0x1000000ull + counter_++); }

 private:
  uint64_t key_;
  uint64_t counter_ = 0;
};

}  // namespace pm::sim
