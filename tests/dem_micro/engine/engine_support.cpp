// SPDX-License-Identifier: MIT
// Helpers shared by the engine tests (see engine_support.hpp).
#include "engine_support.hpp"

#include <cstdint>

namespace admix::dem::test {

Species primary(double gamma, double restitution, double mu_s, double mu_r, double radius) {
  Species s;
  s.name = "primary";
  s.radius = radius;
  s.density = 1500.0;
  s.material.youngs_modulus = 1e8;
  s.material.poisson_ratio = 0.3;
  s.material.restitution = restitution;
  s.material.sliding_friction = mu_s;
  s.material.rolling_friction = mu_r;
  s.work_of_adhesion = gamma;
  return s;
}

double unit_random(unsigned seed, unsigned counter) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) + counter + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

void add_block(World& w, int species, int n, double spacing, double jitter, double v_scale, unsigned seed) {
  unsigned c = 0;
  for (int iz = 0; iz < n; ++iz) {
    for (int iy = 0; iy < n; ++iy) {
      for (int ix = 0; ix < n; ++ix) {
        SphereDef s;
        s.species = species;
        Vec3 jit;
        Vec3 vel;
        for (int a = 0; a < 3; ++a) jit[a] = (unit_random(seed, c++) - 0.5) * jitter * spacing;
        for (int a = 0; a < 3; ++a) vel[a] = (unit_random(seed, c++) - 0.5) * 2.0 * v_scale;
        s.position = Vec3(ix, iy, iz) * spacing + jit;
        s.velocity = vel;
        w.add_sphere(s);
      }
    }
  }
}

}  // namespace admix::dem::test
