// SPDX-License-Identifier: MIT
// Neighbour-list build micro-benchmark on the anchor impact scene (bench/dem/engine_throughput.cpp:
// 5 um JKR primaries on a simple-cubic lattice of spacing d - 10 nm in a sphere of radius R_agg,
// relaxed 4000 steps, shot at 3 m/s at a frozen 100 um sphere 1 um away, dt 5 ns, skin 0.25 um).
// The impact is run once and the positions are recorded every `every` steps; the recorded frames
// are then rebuilt in order by a NeighborList of their own, `repeat` times, and the CPU time per
// build is printed with a checksum of the lists (offsets, pairs, and which pairs kept their history),
// so that two builds of the library can be compared for speed and for identical output.
// After each build the pairs whose spheres overlap are marked touching, as the contact law would,
// so the rule that keeps touching pairs beyond the skin is exercised too.
// Usage: neighbor_build [R_agg_m=24.5e-6] [impact_steps=20000] [every=20] [repeat=5]
#include "anchor_scene.hpp"
#include "dem_micro/dem.hpp"

#include <time.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace admix::dem;

namespace {

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::uint64_t fnv(std::uint64_t h, std::uint64_t v) {
  for (int b = 0; b < 8; ++b) {
    h ^= (v >> (8 * b)) & 0xffu;
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  const double R_agg = argc > 1 ? std::atof(argv[1]) : 24.5e-6;
  const long impact_steps = argc > 2 ? std::atol(argv[2]) : 20000;
  const long every = argc > 3 ? std::atol(argv[3]) : 20;
  const int repeat = argc > 4 ? std::atoi(argv[4]) : 5;
  const double skin = 0.25e-6;

  WorldDef def;
  def.species = admix::bench::anchor_species(0.05);
  def.options.dt = 5e-9;
  def.options.skin = skin;
  def.options.threads = 1;
  World w(def);
  const int n_fines = admix::bench::add_anchor_lattice(w, R_agg);
  w.run(4000);
  admix::bench::aim_at_target(w, n_fines);

  std::vector<std::vector<Vec3>> frames;
  for (long s = 0; s < impact_steps; s += every) {
    frames.emplace_back(w.positions().begin(), w.positions().end());
    w.run(every);
  }
  const std::size_t np = w.n_particles();
  std::vector<double> radius(np);
  std::vector<std::uint8_t> flags(np, 0);
  for (std::size_t p = 0; p < np; ++p) radius[p] = w.radius(static_cast<int>(p));
  flags[np - 1] = kFrozen;

  std::uint64_t sum = 0xcbf29ce484222325ull;
  std::size_t pairs = 0;
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    NeighborList nl;
    nl.set_levels({fine.radius, target.radius}, skin);
    std::uint64_t h = 0xcbf29ce484222325ull;
    double build_cpu = 0.0;
    pairs = 0;
    for (const std::vector<Vec3>& x : frames) {
      const double c0 = cpu_now();
      nl.build(NeighborInput{.position = x, .radius = radius, .flags = flags, .skin = skin, .body = {}});
      build_cpu += cpu_now() - c0;
      pairs += nl.size();
      for (int o : nl.offsets) h = fnv(h, static_cast<std::uint64_t>(o));
      for (std::size_t k = 0; k < nl.size(); ++k) {
        const auto i = static_cast<std::size_t>(nl.owner[k]);
        const auto j = static_cast<std::size_t>(nl.partner[k]);
        h = fnv(h, (static_cast<std::uint64_t>(i) << 32) | j);
        h = fnv(h, nl.history[k].touching ? 1u : 0u);
        nl.history[k].touching = (x[i] - x[j]).norm() <= radius[i] + radius[j];
      }
    }
    if (r == 0) sum = h;
    if (h != sum) std::printf("checksum differs between repeats\n");
    best = std::min(best, build_cpu);
  }
  std::printf("particles %zu frames %zu  pairs/build %.1f  best of %d: %.2f us per build (%.1f ns per particle)"
              "  checksum %016llx\n",
              np, frames.size(), static_cast<double>(pairs) / static_cast<double>(frames.size()), repeat,
              1e6 * best / static_cast<double>(frames.size()),
              1e9 * best / static_cast<double>(frames.size() * np), static_cast<unsigned long long>(sum));
  return 0;
}
