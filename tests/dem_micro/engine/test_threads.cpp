// SPDX-License-Identifier: MIT
// The OpenMP path against the serial one on a scene with everything the parallel reduce does
// besides the pair sums: vibrating walls (wall forces, their work), gravity, and contact begin and
// end events of pairs and walls. A jittered block of adhesive primaries, shaken in a vibrating
// box, 600 steps: two threads (the parallel path forced on for this small scene) must give the
// serial run's positions, velocities, spins, forces, events (every field) and wall work, bit for
// bit; so must three threads, and two ranges run by a team of one thread (a nested region). The
// errors that stop a run on the parallel path are the serial path's (kind, step, particles,
// contact).
#include "dem_micro/dem.hpp"
#include "engine_support.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace admix::dem {
namespace {

struct Outcome {
  std::vector<double> state;  // x, v, w, f of every particle
  std::vector<ContactEvent> events;
  std::vector<double> wall_work;
  bool parallel = false;
};

Outcome shaken_box(int threads) {
  Species s = test::primary(0.02, 0.5, 0.5, 0.05);
  WallMotion shake;
  shake.amplitude = Vec3(0.3e-6, 0.0, 0.2e-6);
  shake.frequency = Vec3(1e5, 0.0, 1.5e5);
  WorldDef wd{.species = {s}};
  wd.walls = make_box_walls(Vec3::Constant(-2.7e-6), Vec3::Constant(6 * 5.2e-6 + 2.7e-6), s.material, 0.01, shake);
  wd.options.gravity = Vec3(0.0, 0.0, -9.81);
  wd.options.contact_events = true;
  wd.options.threads = threads;
  wd.options.parallel_min_particles = 1;
  World w(wd);
  test::add_block(w, 0, 7, 5.2e-6, 0.02, 0.5, 11);
  w.run(600);
  Outcome o;
  o.parallel = w.uses_parallel_path();
  for (std::size_t p = 0; p < w.n_particles(); ++p) {
    const int id = static_cast<int>(p);
    for (const Vec3* v : {&w.position(id), &w.velocity(id), &w.omega(id), &w.force(id)})
      o.state.insert(o.state.end(), v->data(), v->data() + 3);
  }
  o.events = w.events();
  o.wall_work = w.wall_work();
  return o;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_same(const Outcome& serial, const Outcome& two) {
  EXPECT_TRUE(same_bits(serial.state, two.state));
  EXPECT_TRUE(same_bits(serial.wall_work, two.wall_work));
  ASSERT_EQ(serial.events.size(), two.events.size());
  for (std::size_t k = 0; k < serial.events.size(); ++k) {
    const ContactEvent& a = serial.events[k];
    const ContactEvent& b = two.events[k];
    EXPECT_TRUE(a.step == b.step && a.i == b.i && a.j == b.j && a.begin == b.begin &&
                std::memcmp(&a.normal_speed, &b.normal_speed, sizeof(double)) == 0)
        << "event " << k << ": step " << a.step << " (" << a.i << ", " << a.j << ") against step " << b.step << " ("
        << b.i << ", " << b.j << ")";
  }
}

TEST(Threads, WallsEventsAndWallWorkGiveTheSerialBits) {
  omp_set_dynamic(0);
  const Outcome serial = shaken_box(1);
  const Outcome two = shaken_box(2);
  EXPECT_FALSE(serial.parallel);
  EXPECT_TRUE(two.parallel);
  // The scene exercises what it is meant to: pair and wall events, and work by the shaking walls.
  int pair_events = 0;
  int wall_events = 0;
  for (const ContactEvent& e : serial.events) (e.j >= 0 ? pair_events : wall_events) += 1;
  EXPECT_GT(pair_events, 20);
  EXPECT_GT(wall_events, 5);
  double work = 0.0;
  for (double x : serial.wall_work) work += std::abs(x);
  EXPECT_GT(work, 0.0);

  expect_same(serial, two);
}

TEST(Threads, ThreeThreadsAndMoreRangesThanThreadsGiveTheSerialBits) {
  omp_set_dynamic(0);
  const Outcome serial = shaken_box(1);
  const Outcome three = shaken_box(3);
  EXPECT_TRUE(three.parallel);
  expect_same(serial, three);
  // Inside an active region with one active level allowed, the world's regions get teams of one
  // thread: one thread runs both ranges of the two-thread split.
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  Outcome nested;
  int outer = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    {
      outer = omp_get_num_threads();
      nested = shaken_box(2);
    }
  }
  omp_set_max_active_levels(levels);
  EXPECT_EQ(outer, 2);
  EXPECT_TRUE(nested.parallel);
  expect_same(serial, nested);
}

struct Stop {
  SimulationError::Kind kind = SimulationError::Kind::EnergyCreated;
  std::int64_t step = -1;
  int i = -2;
  int j = -2;
  int contact = -2;
  bool parallel = false;
};

// Two touching adhesive spheres and a third apart; after 3 steps `spoil` sets a non-finite value.
template <class Spoil>
Stop stopped_run(int threads, Spoil spoil) {
  WorldDef wd{.species = {test::primary(0.02, 0.5, 0.5)}};
  wd.options.threads = threads;
  wd.options.parallel_min_particles = 1;
  World w(wd);
  w.add_sphere({.species = 0, .position = Vec3::Zero()});
  w.add_sphere({.species = 0, .position = Vec3(5e-6 - 8e-9, 0, 0)});
  w.add_sphere({.species = 0, .position = Vec3(0, 0, 1e-4)});
  w.run(3);
  spoil(w);
  Stop s;
  s.parallel = w.uses_parallel_path();
  try {
    w.run(10);
  } catch (const SimulationError& e) {
    s = Stop{e.kind(), e.step(), e.particle_i(), e.particle_j(), e.contact(), s.parallel};
  }
  return s;
}

TEST(Threads, ErrorsAreTheSerialOnes) {
  omp_set_dynamic(0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto spin = [&](World& w) { w.set_omega(0, Vec3(0, nan, 0)); };      // the contact's force
  auto free_spin = [&](World& w) { w.set_omega(2, Vec3(nan, 0, 0)); };  // the velocity check
  for (int threads : {2, 3}) {
    const Stop a = stopped_run(1, spin);
    const Stop b = stopped_run(threads, spin);
    EXPECT_FALSE(a.parallel);
    EXPECT_TRUE(b.parallel);
    EXPECT_EQ(a.kind, SimulationError::Kind::NonFinite);
    EXPECT_EQ(a.contact, 0);
    EXPECT_TRUE(a.kind == b.kind && a.step == b.step && a.i == b.i && a.j == b.j && a.contact == b.contact)
        << threads << " threads: contact " << b.contact << " step " << b.step;
    const Stop c = stopped_run(1, free_spin);
    const Stop d = stopped_run(threads, free_spin);
    EXPECT_EQ(c.kind, SimulationError::Kind::NonFinite);
    EXPECT_EQ(c.i, 2);
    EXPECT_TRUE(c.kind == d.kind && c.step == d.step && c.i == d.i && c.j == d.j && c.contact == d.contact)
        << threads << " threads: particle " << d.i << " step " << d.step;
  }
}

}  // namespace
}  // namespace admix::dem
