#pragma once
// Counter-based hashing for the LDV model's seeded randomness: every random quantity is a pure
// function of (seed, what, where), so results do not depend on the order of calls.
#include <cmath>
#include <cstdint>

namespace ldv::sim {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline std::uint64_t hash_combine(std::uint64_t h, std::uint64_t v) {
  return splitmix64(h ^ splitmix64(v + 0x632be59bd9b4e019ULL));
}

// Uniform in [0, 1).
inline double hash_uniform(std::uint64_t h) {
  return static_cast<double>(splitmix64(h) >> 11) * (1.0 / 9007199254740992.0);
}

// Standard normal (Box-Muller on two derived uniforms).
inline double hash_normal(std::uint64_t h) {
  const double u1 = 1.0 - hash_uniform(hash_combine(h, 1));  // (0, 1]
  const double u2 = hash_uniform(hash_combine(h, 2));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace ldv::sim
