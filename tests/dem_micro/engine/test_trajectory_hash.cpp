// SPDX-License-Identifier: MIT
// Determinism guard of the engine: the anchor impact of the benchmarks (bench/dem/anchor_scene.hpp:
// the 480-primary JKR lattice agglomerate, relaxed 4000 steps, shot at 3 m/s at a frozen 100 um
// sphere, dt 5 ns, skin 0.25 um, mu_r 0.05, 20000 impact steps, as configs/bench/impact_478.toml)
// ends in a state whose positions, velocities and spins are hashed bit for bit (FNV-1a over the
// doubles). A change that moves any trajectory by one ulp changes the hash: such a change must
// update the constant on purpose and say why. A second test holds the OpenMP path (two threads,
// forced on for this small scene) to the same bits as the serial path over a shorter run.
#include "bench/dem/anchor_scene.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>

namespace admix::dem {
namespace {

std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < n; ++k) {
    h ^= p[k];
    h *= 0x100000001b3ull;
  }
  return h;
}

// Hash of every particle's x, v, w (in id order) and the step count.
std::uint64_t state_hash(const World& w) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t p = 0; p < w.n_particles(); ++p) {
    const int id = static_cast<int>(p);
    for (const Vec3* v : {&w.position(id), &w.velocity(id), &w.omega(id)}) h = fnv1a(h, v->data(), 3 * sizeof(double));
  }
  const std::int64_t steps = w.step_count();
  return fnv1a(h, &steps, sizeof steps);
}

std::uint64_t anchor_impact_hash(long relax_steps, long impact_steps, int threads, std::size_t* touching = nullptr) {
  const std::size_t parallel_from = threads > 1 ? 1 : 4000;
  World w(WorldDef{.species = bench::anchor_species(0.05),
                   .options = {.dt = 5e-9, .skin = 2.5e-7, .threads = threads, .parallel_min_particles = parallel_from}});
  const int n = bench::add_anchor_lattice(w, 24.5e-6);
  EXPECT_EQ(n, 480);
  EXPECT_EQ(w.uses_parallel_path(), threads > 1);
  w.run(relax_steps);
  bench::aim_at_target(w, n);
  w.run(impact_steps);
  if (touching) *touching = w.n_touching();
  return state_hash(w);
}

TEST(TrajectoryHash, AnchorImpactEndsInTheRecordedBits) {
  std::size_t touching = 0;
  const std::uint64_t h = anchor_impact_hash(4000, 20000, 1, &touching);
  std::printf("anchor impact: hash 0x%016llx, %zu touching contacts\n", static_cast<unsigned long long>(h), touching);
  EXPECT_EQ(h, 0x534b8584fcecc94aull) << std::hex << "got 0x" << h;
}

// Short (30 + 100 steps: the agglomerate reaches the target after about 67): on a shared machine each
// OpenMP barrier may wait for a descheduled thread, which makes the threaded run slow.
TEST(TrajectoryHash, TwoThreadsGiveTheSerialBits) {
  const std::uint64_t serial = anchor_impact_hash(30, 100, 1);
  const std::uint64_t threaded = anchor_impact_hash(30, 100, 2);
  EXPECT_EQ(serial, threaded);
}

}  // namespace
}  // namespace admix::dem
