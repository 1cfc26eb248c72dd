// SPDX-License-Identifier: MIT
// Collisions told from contact begins (mixer_stats.hpp) on engine runs with an analytic answer: a
// sphere dropped on a plate with restitution e collides at each bounce whose apex e^(2k) h0 clears
// the rule's gap (the later, smaller bounces are re-touches of the last collision), a sphere
// resting or sliding on a vibrating plate chatters but collides once, the pair classes and pairs
// keep their own histories (across a checkpoint too), a touch handed from one sub-sphere pair to
// another is one touch, and touches present at the drive's start are not collisions.
#include "dem_micro/dem.hpp"
#include "dem_micro/scenes/mixer_stats.hpp"
#include "scenes_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace admix::dem {
namespace {

using V3 = Eigen::Vector3d;

constexpr double kR = 50e-6;  // carrier radius, m
constexpr double kG = 9.81;   // m/s^2

// One carrier sphere above a plate at z = 0 (optionally vibrating along z), gravity, events on.
World plate_world(ContactLawKind law, const V3& amplitude, const V3& frequency) {
  WorldDef wd;
  Species s;
  s.name = "carrier";
  s.radius = kR;
  s.density = 1540.0;
  s.material = Material{.youngs_modulus = 1e8, .poisson_ratio = 0.3, .restitution = 0.5, .sliding_friction = 0.5};
  s.contact_law = law;
  wd.species = {s};
  WallDef plate{.name = "plate", .kind = WallKind::Plane, .point = V3::Zero(), .direction = V3::UnitZ(), .material = s.material};
  plate.motion.amplitude = amplitude;
  plate.motion.frequency = frequency;
  wd.walls = {plate};
  wd.options.gravity = V3(0.0, 0.0, -kG);
  wd.options.contact_events = true;
  return World(wd);
}

MixerLayout one_carrier() {
  MixerLayout L;
  L.n_particles = 1;
  L.radius = {kR};
  L.role = {static_cast<int>(Role::Carrier)};
  L.carrier_of = {0};
  L.agglomerate_of = {-1};
  L.carrier_radius = {kR};
  return L;
}

// Runs the world for `duration` and counts its events with the rule's gap fraction.
records::CollisionStats count_run(World& w, const MixerLayout& L, double gap_fraction, double duration) {
  CollisionCounter counter(L, 1, {0.0, 1e-4, 1e-3, 1e-2, 1.0}, {1, 2}, 0, CollisionRule{w.dt(), gap_fraction});
  const auto steps = static_cast<std::int64_t>(duration / w.dt());
  for (std::int64_t s = 0; s < steps; s += 2000) {
    w.run(std::min<std::int64_t>(2000, steps - s));
    counter.count(w.events());
    w.clear_events();
  }
  return counter.finish(duration, "full");
}

const records::SpeedHistogram& carrier_wall(const records::CollisionStats& s) { return s.speed_by_class.at(1); }

TEST(MixerCollisions, BouncingSphereCollidesAtTheBouncesWhoseApexClearsTheGap) {
  // Linear spring-dashpot: the restitution is e exactly, so rebound k leaves at e^k v0 and peaks
  // at h_k = e^(2k) h0. Dropped from h0 = 32 f R, the apexes are 8, 2, 0.5, ... f R: the drop and
  // the two bounces after it collide, the rest (raw begins all) re-touch the third collision.
  const double f = 0.01, e = 0.5, h0 = 32.0 * f * kR;
  World w = plate_world(ContactLawKind::LinearSpringDashpot, V3::Zero(), V3::Zero());
  w.add_sphere(SphereDef{.species = 0, .position = V3(0.0, 0.0, kR + h0)});
  const MixerLayout L = one_carrier();
  const double v0 = std::sqrt(2.0 * kG * h0);
  const double settle = 2.0 * v0 / kG * (1.0 + e / (1.0 - e));  // fall and every flight after it, s
  const records::CollisionStats s = count_run(w, L, f, 1.5 * settle);
  long long expected = 1;
  for (int k = 1; k < 60; ++k) expected += std::pow(e, 2 * k) * h0 > f * kR;
  ASSERT_EQ(expected, 3);
  EXPECT_EQ(carrier_wall(s).n_events, expected);
  // The first-touch speeds of the collisions: v0, e v0, e^2 v0 (measured 2.3 % below: gravity
  // acts during the contacts and the rebound starts from the sagged overlap; a bounce more or
  // less would move the mean by a third).
  EXPECT_NEAR(carrier_wall(s).mean_m_s, v0 * (1.0 + e + e * e) / 3.0, 0.04 * v0 * (1.0 + e + e * e) / 3.0);
  // The smaller bounces were seen as contact begins and merged, not lost.
  EXPECT_GE(carrier_wall(s).n_contact_begins, expected + 2);
  EXPECT_DOUBLE_EQ(s.carrier_wall_rate_per_s, static_cast<double>(expected) / (1.5 * settle));
  EXPECT_GT(s.carrier_wall_contact_rate_per_s, s.carrier_wall_rate_per_s);
  EXPECT_EQ(s.carrier_carrier_rate_per_s, 0.0);
  // With a gap fraction of 0 every bounce that opens the contact is a collision.
  World w0 = plate_world(ContactLawKind::LinearSpringDashpot, V3::Zero(), V3::Zero());
  w0.add_sphere(SphereDef{.species = 0, .position = V3(0.0, 0.0, kR + h0)});
  const records::CollisionStats s0 = count_run(w0, L, 0.0, 1.5 * settle);
  EXPECT_EQ(carrier_wall(s0).n_events, carrier_wall(s0).n_contact_begins);
  EXPECT_EQ(carrier_wall(s0).n_contact_begins, carrier_wall(s).n_contact_begins);
}

TEST(MixerCollisions, SphereRestingOrSlidingOnAVibratingPlateChattersButCollidesOnce) {
  // The plate moves at 5 kHz with a peak acceleration of 1.5 g (amplitude 15 nm, peak speed
  // 0.47 mm/s): it throws the sphere off at every cycle, hops of some 10 nm, far below the gap
  // f R = 0.5 um. The sphere is dropped from 0.5 um (its first rebound, 1.8 mm/s off the plate,
  // peaks at about 0.17 um, below the gap too), resting or sliding at 5 mm/s across the plate.
  const double freq = 5000.0, omega = 2.0 * std::numbers::pi * freq, amplitude = 1.5 * kG / (omega * omega);
  const double h0 = 0.5e-6, v0 = std::sqrt(2.0 * kG * h0);
  for (const double slide : {0.0, 5e-3}) {
    World w = plate_world(ContactLawKind::Jkr, V3(0.0, 0.0, amplitude), V3(0.0, 0.0, freq));
    w.add_sphere(SphereDef{.species = 0, .position = V3(0.0, 0.0, kR + h0), .velocity = V3(slide, 0.0, 0.0)});
    const records::CollisionStats s = count_run(w, one_carrier(), 0.01, 10e-3);
    EXPECT_EQ(carrier_wall(s).n_events, 1) << "slide " << slide;
    EXPECT_GE(carrier_wall(s).n_contact_begins, 20) << "slide " << slide;  // the chatter was there
    // Its one collision is the drop: v0 against the plate's speed at that moment.
    EXPECT_NEAR(carrier_wall(s).mean_m_s, v0, amplitude * omega + 0.01 * v0) << "slide " << slide;
  }
}

TEST(MixerCollisions, PairClassesAndPairsKeepTheirOwnHistories) {
  // Carriers 0 (particles 0, 1) and 1 (particle 2), a free drug (3) in a cluster of 2 with 4.
  MixerLayout L;
  L.radius = {kR, kR, kR, 2.5e-6, 2.5e-6};
  L.role = {0, 0, 0, 1, 1};
  L.carrier_of = {0, 0, 1, -1, -1};
  L.agglomerate_of = {-1, -1, -1, 0, 0};
  L.carrier_radius = {kR, kR};
  const double dt = 1e-7;  // gap of a re-touch after n steps at speeds u: u n dt / 4 against f R = 0.5 um
  CollisionCounter cc(L, 2, {0.0, 1.0}, {1, 2, 10}, 0, CollisionRule{dt, 0.01});
  Attachment att;
  att.owner = {0, 0, 1, -1, -1};
  att.free_cluster = {-1, -1, -1, 0, 0};
  att.free_cluster_size = {2};
  cc.set_clusters(att);
  const std::vector<ContactEvent> ev{
      {10, 0, 2, true, 0.01},    {20, 0, 2, false, -0.005},  // carriers 0-1 touch
      {30, 1, 2, true, 0.001},                                // another sub-sphere, 10 steps later: the same collision
      {40, 1, 2, false, -0.001},
      {40, 0, -1, true, 0.02},                                // carrier 0 on wall 0: its own class, a collision
      {50, 0, -1, false, -0.01},
      {60, 0, -2, true, 0.02},                                // wall 1: another pair
      {70, 0, -1, true, 0.002},                               // wall 0 again at once: the same collision
      {40040, 0, 2, true, 0.1},                               // carriers 0-1 after 40000 steps at 0.05 m/s: 50 um apart
      {80, 3, 2, true, 0.05},   {90, 3, 2, false, -0.05},     // the free cluster hits carrier 1
      {95, 4, 2, true, 0.05},                                 // the same cluster, same interval: one impact
      {96, 3, 0, true, 0.05},                                 // ... and carrier 0: another
  };
  cc.count(ev);
  const records::CollisionStats s = cc.finish(1.0, "full");
  const auto& by = s.speed_by_class;
  ASSERT_EQ(by.size(), 3u);
  EXPECT_EQ(by[0].pair_class, "carrier-carrier");
  EXPECT_EQ(by[0].n_events, 2);
  EXPECT_EQ(by[0].n_contact_begins, 3);
  EXPECT_DOUBLE_EQ(by[0].mean_m_s, (0.01 + 0.1) / 2);
  EXPECT_EQ(by[1].n_events, 2);
  EXPECT_EQ(by[1].n_contact_begins, 3);
  EXPECT_EQ(by[2].n_events, 2);
  EXPECT_EQ(by[2].n_contact_begins, 2);
  EXPECT_DOUBLE_EQ(s.carrier_carrier_rate_per_s, 2.0 * 2 / 2);
  EXPECT_DOUBLE_EQ(s.carrier_carrier_contact_rate_per_s, 2.0 * 3 / 2);
  EXPECT_DOUBLE_EQ(s.carrier_wall_rate_per_s, 2.0 / 2);
  EXPECT_DOUBLE_EQ(s.carrier_wall_contact_rate_per_s, 3.0 / 2);
  EXPECT_DOUBLE_EQ(s.cluster_carrier_rate_per_s[1], 2.0 / 2);
  EXPECT_DOUBLE_EQ(s.collision_gap_fraction, 0.01);
  // Checkpointed and restored, the counter goes on as if never stopped: saved right after two
  // touches ended, the re-touches after the restore are judged by the saved end step (carriers
  // 0-1: 10 steps later, the same collision; a lost end would make it a first touch) and end
  // speed (wall 1: 1000 steps after leaving at 0.1 m/s, 1.25 um apart; a lost speed gives no
  // gap), and the restored interval keeps the cluster's impact on carrier 0 counted once.
  const std::vector<ContactEvent> ends{{40050, 0, 2, false, -0.1}, {40100, 0, -2, false, -0.1}};
  cc.count(ends);
  ByteWriter w;
  cc.save(w);
  CollisionCounter back(L, 2, {0.0, 1.0}, {1, 2, 10}, 0, CollisionRule{dt, 0.01});
  ByteReader r(w.bytes());
  back.load(r);
  const std::vector<ContactEvent> more{{40060, 0, 2, true, 0.001}, {41100, 0, -2, true, 0.0}, {41200, 4, 0, true, 0.05}};
  cc.count(more);
  back.count(more);
  const records::CollisionStats a = cc.finish(1.0, "full");
  const records::CollisionStats b = back.finish(1.0, "full");
  EXPECT_EQ(b.speed_by_class[0].n_contact_begins, 4);
  EXPECT_EQ(b.speed_by_class[0].n_events, 2);
  EXPECT_EQ(b.speed_by_class[1].n_contact_begins, 4);
  EXPECT_EQ(b.speed_by_class[1].n_events, 3);
  EXPECT_EQ(b.speed_by_class[2].n_events, 2);
  test::expect_same_collision_stats(b, a);
}

// Multisphere carriers 0 (particles 0, 1) and 1 (particle 2): a touch that passes from one
// sub-sphere pair to another within one step is one touch, in either order of the two events,
// and a touch present when the drive starts (primed) goes on uncounted.
TEST(MixerCollisions, HandoverWithinAStepAndTouchesAtTheStartAreOneTouch) {
  MixerLayout L;
  L.radius = {kR, kR, kR};
  L.role = {0, 0, 0};
  L.carrier_of = {0, 0, 1};
  L.agglomerate_of = {-1, -1, -1};
  L.carrier_radius = {kR, kR};
  const double dt = 1e-7;
  auto counted = [&](const std::vector<ContactEvent>& primed, const std::vector<ContactEvent>& ev) {
    CollisionCounter cc(L, 2, {0.0, 1.0}, {1, 2}, 0, CollisionRule{dt, 0.01});
    cc.prime(primed);
    cc.count(ev);
    const records::SpeedHistogram& h = cc.finish(1.0, "full").speed_by_class[0];
    return std::pair<long long, long long>{h.n_contact_begins, h.n_events};
  };
  using P = std::pair<long long, long long>;
  EXPECT_EQ(counted({}, {{10, 0, 2, true, 0.01}, {100, 0, 2, false, -0.001}, {100, 1, 2, true, 0.001}}), P(1, 1));
  EXPECT_EQ(counted({}, {{10, 0, 2, true, 0.01}, {100, 1, 2, true, 0.001}, {100, 0, 2, false, -0.001}}), P(1, 1));
  // Without the handover rule the first order would count a second contact begin:
  EXPECT_EQ(counted({}, {{10, 0, 2, true, 0.01}, {100, 0, 2, false, -0.001}, {101, 1, 2, true, 0.001}}), P(2, 1));
  // Touching at the start through sub-sphere 0; sub-sphere 1 touches as well, both let go, and the
  // carriers meet again 40000 steps later at 0.05 m/s (50 um apart): one collision.
  const std::vector<ContactEvent> later{{10, 1, 2, true, 0.01}, {20, 0, 2, false, -0.05}, {30, 1, 2, false, -0.05},
                                        {40030, 0, 2, true, 0.05}};
  EXPECT_EQ(counted({{0, 0, 2, true, 0.0}}, later), P(1, 1));
  EXPECT_EQ(counted({}, later), P(2, 2));  // unprimed, the second sub-sphere pair's touch is a first touch
}

}  // namespace
}  // namespace admix::dem
