// SPDX-License-Identifier: MIT
// Neighbour search (docs/methods/contact.md, Ogarko & Luding 2012 hierarchical grid):
//   * at a 100:1 size ratio, with fines spread over a domain 10^4 fine diameters wide, the list
//     holds exactly the pairs a brute-force O(N^2) scan finds within the skin, the world finds
//     exactly the brute-force contacts, and the grids' memory stays of the order of N;
//   * contact history is carried across rebuilds exactly (a run that rebuilds every step gives
//     the same bits as one that rebuilds on the displacement criterion);
//   * an adhesive contact stretched beyond touching survives a rebuild, and the list keeps a
//     touching pair even when its gap exceeds the skin;
//   * with three size levels, each large enough to be gridded (so small particles search the
//     grids of larger ones), and a row of cells long enough for the binary search within a row,
//     the list holds exactly the brute-force pairs in the documented order (owner of the smaller
//     level or lower index, partners ascending), frozen, removed and same-body pairs left out, and
//     a rebuild after a move carries every history and keeps the touching pairs.
#include "engine_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <set>
#include <utility>

namespace admix::dem {
namespace {

using test::primary;
using test::unit_random;

Vec3 random_unit(unsigned seed, unsigned c) {
  const double z = 2.0 * unit_random(seed, c) - 1.0;
  const double phi = 2.0 * std::numbers::pi * unit_random(seed, c + 1);
  const double s = std::sqrt(1.0 - z * z);
  return Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

TEST(NeighborList, HundredToOneSizeRatioMatchesBruteForceAndStaysSmall) {
  const Species fine = primary(0.0, 0.5, 0.0, 0.0, 1e-6);
  const Species carrier = primary(0.0, 0.5, 0.0, 0.0, 100e-6);
  // Random fines may overlap each other deeply: this is a geometry test, so the overlap stop is off.
  World w(WorldDef{.species = {fine, carrier}, .options = {.max_overlap_fraction = 100.0}});
  const std::vector<Vec3> centres = {Vec3(0, 0, 0), Vec3(450e-6, 0, 0), Vec3(0, 420e-6, 30e-6)};
  for (const Vec3& c : centres) w.add_sphere({.species = 1, .position = c});
  unsigned counter = 0;
  // Fines on the carriers' surfaces: overlapping (up to 0.3 r), touching, within the skin, beyond it.
  for (int k = 0; k < 1500; ++k) {
    const Vec3& c = centres[static_cast<std::size_t>(k % 3)];
    const Vec3 u = random_unit(1, counter);
    counter += 2;
    const double gap = (unit_random(1, counter++) * 1.3 - 0.3) * 1e-6;
    w.add_sphere({.species = 0, .position = c + u * (100e-6 + 1e-6 + gap)});
  }
  // Fines spread over a 2 mm cube: a single dense grid of fine cells would need ~10^8 cells.
  for (int k = 0; k < 500; ++k) {
    Vec3 x;
    for (int a = 0; a < 3; ++a) x[a] = (unit_random(2, counter++) - 0.5) * 2e-3;
    w.add_sphere({.species = 0, .position = x});
  }
  w.evaluate_forces();
  const NeighborList& nl = w.neighbor_list();
  const double skin = w.skin();
  const std::size_t n = w.n_particles();

  std::set<std::pair<int, int>> brute_list;
  std::set<std::pair<int, int>> brute_touch;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dist = (w.position(static_cast<int>(i)) - w.position(static_cast<int>(j))).norm();
      const double rs = w.radius(static_cast<int>(i)) + w.radius(static_cast<int>(j));
      if (dist < rs + skin) brute_list.emplace(static_cast<int>(i), static_cast<int>(j));
      if (dist <= rs) brute_touch.emplace(static_cast<int>(i), static_cast<int>(j));
    }
  }
  std::set<std::pair<int, int>> listed;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const int a = nl.owner[k];
    const int b = nl.partner[k];
    EXPECT_TRUE(listed.emplace(std::min(a, b), std::max(a, b)).second) << "pair listed twice";
  }
  EXPECT_EQ(listed, brute_list);
  std::set<std::pair<int, int>> touching;
  for (const ContactInfo& c : w.contacts()) touching.emplace(std::min(c.i, c.j), std::max(c.i, c.j));
  EXPECT_EQ(touching, brute_touch);
  EXPECT_GT(brute_touch.size(), 300u);
  EXPECT_GT(brute_list.size(), brute_touch.size());
  // Two size levels; the hash tables hold at most ~4 slots per particle.
  EXPECT_EQ(nl.n_levels(), 2);
  EXPECT_LE(nl.grid_cells(), n);
  EXPECT_LE(nl.hash_slots(), 4 * n + 64);
}

// Squared-distance test of the list itself (bitwise the same expression, so no pair at the
// cut-off can fall on different sides).
bool within_cut(const std::vector<Vec3>& x, const std::vector<double>& r, double skin, std::size_t i, std::size_t j) {
  const double cut = r[i] + r[j] + skin;
  return (x[j] - x[i]).squaredNorm() < cut * cut;
}

TEST(NeighborList, ThreeGriddedLevelsMatchBruteForceAndCarryHistory) {
  const double skin = 0.3e-6;
  NeighborList nl;
  nl.set_levels({1e-6, 1.6e-6, 3e-6, 10e-6}, skin);
  ASSERT_EQ(nl.n_levels(), 3);
  auto level = [](double r) { return r < 2e-6 ? 0 : (r < 5e-6 ? 1 : 2); };
  std::vector<Vec3> x;
  std::vector<double> r;
  unsigned counter = 0;
  auto add = [&](double radius, double half_width) {
    Vec3 p;
    for (int a = 0; a < 3; ++a) p[a] = (unit_random(3, counter++) - 0.5) * 2.0 * half_width;
    x.push_back(p);
    r.push_back(radius);
  };
  // A dense cloud of small particles (two radii in one level), medium ones around and through it,
  // large ones further out; every level has far more members than the direct-scan limit.
  for (int k = 0; k < 1200; ++k) add(k % 3 == 0 ? 1.6e-6 : 1e-6, 15e-6);
  for (int k = 0; k < 300; ++k) add(3e-6, 30e-6);
  for (int k = 0; k < 40; ++k) add(10e-6, 60e-6);
  // A line of small particles along x, 1.9 r apart (overlapping): one row of ~40 occupied cells.
  for (int k = 0; k < 60; ++k) {
    x.emplace_back(-40e-6 + 1.9e-6 * k, 20e-6, -20e-6);
    r.push_back(1e-6);
  }
  const std::size_t n = x.size();
  std::vector<std::uint8_t> flags(n, 0);
  std::vector<int> body(n, -1);
  for (std::size_t p = 0; p < n; ++p) {
    if (p % 7 == 0) flags[p] |= kFrozen;
    if (p % 29 == 5) flags[p] |= kRemoved;
    if (p % 17 == 0) body[p] = static_cast<int>(p % 3);
  }
  auto listed_ok = [&](std::size_t i, std::size_t j) {
    if ((flags[i] | flags[j]) & kRemoved) return false;
    if ((flags[i] & kFrozen) && (flags[j] & kFrozen)) return false;
    return body[i] < 0 || body[i] != body[j];
  };
  auto check_order = [&] {
    ASSERT_EQ(nl.offsets.size(), n + 1);
    for (std::size_t p = 0; p < n; ++p) {
      for (int k = nl.offsets[p]; k < nl.offsets[p + 1]; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        const auto j = static_cast<std::size_t>(nl.partner[ku]);
        EXPECT_EQ(nl.owner[ku], static_cast<int>(p));
        if (k > nl.offsets[p]) {
          EXPECT_LT(nl.partner[ku - 1], nl.partner[ku]) << "partners not ascending";
        }
        const int lp = level(r[p]);
        const int lj = level(r[j]);
        EXPECT_TRUE(lp < lj || (lp == lj && p < j)) << "pair " << p << "-" << j << " has the wrong owner";
      }
    }
  };
  auto pair_key = [](std::size_t i, std::size_t j) { return std::make_pair(std::min(i, j), std::max(i, j)); };

  nl.build(NeighborInput{.position = x, .radius = r, .flags = flags, .skin = skin, .body = body});
  check_order();
  std::set<std::pair<std::size_t, std::size_t>> brute;
  std::size_t cross_level = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (listed_ok(i, j) && within_cut(x, r, skin, i, j)) {
        brute.insert(pair_key(i, j));
        cross_level += level(r[i]) != level(r[j]) ? 1 : 0;
      }
    }
  }
  std::set<std::pair<std::size_t, std::size_t>> listed;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    listed.insert(pair_key(static_cast<std::size_t>(nl.owner[k]), static_cast<std::size_t>(nl.partner[k])));
  }
  EXPECT_EQ(listed.size(), nl.size()) << "a pair is listed twice";
  EXPECT_EQ(listed, brute);
  EXPECT_GT(brute.size(), 2000u);
  EXPECT_GT(cross_level, 200u);
  EXPECT_LE(nl.grid_cells(), n);
  EXPECT_LE(nl.hash_slots(), 4 * n + 64);

  // Mark every third pair touching with a history that names it, move every particle by up to
  // 0.2 um (some touching pairs end beyond the skin), rebuild.
  std::map<std::pair<std::size_t, std::size_t>, double> marked;
  for (std::size_t k = 0; k < nl.size(); k += 3) {
    const auto i = static_cast<std::size_t>(nl.owner[k]);
    const auto j = static_cast<std::size_t>(nl.partner[k]);
    nl.history[k].touching = true;
    nl.history[k].a = static_cast<double>(i * n + j);
    marked[pair_key(i, j)] = nl.history[k].a;
  }
  for (Vec3& p : x) {
    for (int a = 0; a < 3; ++a) p[a] += (unit_random(4, counter++) - 0.5) * 0.4e-6;
  }
  nl.build(NeighborInput{.position = x, .radius = r, .flags = flags, .skin = skin, .body = body});
  check_order();
  std::set<std::pair<std::size_t, std::size_t>> expected;
  std::size_t kept_beyond = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool near = listed_ok(i, j) && within_cut(x, r, skin, i, j);
      const bool kept = marked.count(pair_key(i, j)) > 0;
      if (near || kept) expected.insert(pair_key(i, j));
      kept_beyond += (kept && !near) ? 1 : 0;
    }
  }
  listed.clear();
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const auto i = static_cast<std::size_t>(nl.owner[k]);
    const auto j = static_cast<std::size_t>(nl.partner[k]);
    listed.insert(pair_key(i, j));
    const auto m = marked.find(pair_key(i, j));
    if (m != marked.end()) {
      EXPECT_TRUE(nl.history[k].touching);
      EXPECT_EQ(nl.history[k].a, m->second);
    } else {
      EXPECT_FALSE(nl.history[k].touching);
      EXPECT_EQ(nl.history[k].a, 0.0);
    }
  }
  EXPECT_EQ(listed, expected);
  EXPECT_GT(kept_beyond, 0u);
}

// A frictional, damped, adhesive cluster in motion; `rebuild_every_step` forces a rebuild each step.
std::vector<Vec3> run_cluster(bool rebuild_every_step, std::int64_t* rebuilds) {
  const Species s = primary(0.02, 0.5, 0.5, 0.05);
  World w(WorldDef{.species = {s}});
  test::add_block(w, 0, 3, 2 * s.radius - 12e-9, 0.01, 0.3, 17);
  for (int k = 0; k < 3000; ++k) {
    if (rebuild_every_step) w.request_rebuild();
    w.step();
  }
  *rebuilds = w.stats().rebuilds;
  std::vector<Vec3> out(w.positions().begin(), w.positions().end());
  out.insert(out.end(), w.omegas().begin(), w.omegas().end());
  return out;
}

TEST(NeighborList, HistoryIsCarriedExactlyAcrossRebuilds) {
  std::int64_t r_normal = 0;
  std::int64_t r_forced = 0;
  const std::vector<Vec3> a = run_cluster(false, &r_normal);
  const std::vector<Vec3> b = run_cluster(true, &r_forced);
  EXPECT_GT(r_forced, 10 * r_normal);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0);
}

TEST(NeighborList, StretchedAdhesiveContactSurvivesARebuild) {
  // Two attached JKR spheres pulled apart at 0.1 m/s each: the neck stretches to about
  // -0.55 delta_C and springs back. World a rebuilds its list while the neck is stretched; world
  // b does not. Both must keep the contact and stay bit-identical.
  const Species s = primary(0.02, 1.0);
  auto make = [&] {
    World w(WorldDef{.species = {s}});
    w.add_sphere({.species = 0, .position = Vec3::Zero(), .velocity = Vec3(-0.1, 0, 0)});
    w.add_sphere({.species = 0, .position = Vec3(2 * s.radius - 5e-9, 0, 0), .velocity = Vec3(0.1, 0, 0)});
    w.evaluate_forces();
    return w;
  };
  World a = make();
  World b = make();
  const ContactScale cs = a.contact_scale(0, 1);
  int stretched_rebuilds = 0;
  double min_overlap = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const std::vector<ContactInfo> c = a.contacts();
    ASSERT_EQ(c.size(), 1u) << "the contact broke at step " << k;
    min_overlap = std::min(min_overlap, c[0].overlap);
    if (c[0].overlap < -0.3 * cs.law.jkr.delta_C) {
      EXPECT_GT(c[0].force_on_i.x(), 0.0);  // tensile: i is pulled towards j (+x)
      a.request_rebuild();
      ++stretched_rebuilds;
    }
    a.step();
    b.step();
  }
  EXPECT_GT(stretched_rebuilds, 0);
  EXPECT_LT(min_overlap, -0.5 * cs.law.jkr.delta_C);
  EXPECT_GT(a.stats().rebuilds, b.stats().rebuilds);
  ASSERT_EQ(b.contacts().size(), 1u);
  EXPECT_EQ(a.position(1), b.position(1));
  EXPECT_EQ(a.velocity(1), b.velocity(1));
}

TEST(NeighborList, TouchingPairIsKeptBeyondTheSkin) {
  NeighborList nl;
  const double r = 1e-6;
  nl.set_levels({r}, 1e-9);
  std::vector<Vec3> x = {Vec3::Zero(), Vec3(2 * r, 0, 0)};
  std::vector<double> radius = {r, r};
  std::vector<std::uint8_t> flags = {0, 0};
  nl.build(NeighborInput{x, radius, flags, 1e-9});
  ASSERT_EQ(nl.size(), 1u);
  nl.history[0].touching = true;
  nl.history[0].a = 1.5e-7;
  nl.history[0].xi = Vec3(0, 1e-9, 0);
  x[1].x() += 5e-9;  // gap 5 nm > skin 1 nm
  nl.build(NeighborInput{x, radius, flags, 1e-9});
  ASSERT_EQ(nl.size(), 1u);
  EXPECT_TRUE(nl.history[0].touching);
  EXPECT_EQ(nl.history[0].a, 1.5e-7);
  EXPECT_EQ(nl.history[0].xi, Vec3(0, 1e-9, 0));
  nl.history[0].touching = false;  // broken: dropped at the next build
  nl.build(NeighborInput{x, radius, flags, 1e-9});
  EXPECT_EQ(nl.size(), 0u);
  // Two frozen particles are never paired; a removed particle is never listed.
  x[1].x() = 2 * r;
  flags = {kFrozen, kFrozen};
  nl.build(NeighborInput{x, radius, flags, 1e-9});
  EXPECT_EQ(nl.size(), 0u);
  flags = {0, kRemoved};
  nl.build(NeighborInput{x, radius, flags, 1e-9});
  EXPECT_EQ(nl.size(), 0u);
}

}  // namespace
}  // namespace admix::dem
