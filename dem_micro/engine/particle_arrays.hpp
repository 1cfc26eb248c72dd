// SPDX-License-Identifier: MIT
// The per-particle state of a World as a structure of arrays, indexed by particle id: what the
// hot loops of the step read and write for every particle (the pair loop reads x, r, v, w, vp,
// wp and adds into f, t; the kicks and the drift read f, t, inv_m, inv_i, flags, x_build and
// write x, v, w, vp, wp). Kept together and apart from the per-pair scratch (pair_scratch.hpp)
// and the body bookkeeping (body_book.hpp), so that a particle grows in one place (add) and the
// kicks see one record of plain arrays. Sub-spheres of rigid bodies are particles here too,
// with m = inv_m = inv_i = 0 (their bodies hold mass and inertia).
#pragma once

#include "dem_micro/engine/neighbor_list.hpp"  // ParticleFlag

#include <cstddef>
#include <cstdint>
#include <vector>

namespace admix::dem {

struct ParticleArrays {
  // Hot fields first.
  std::vector<Vec3> x, v, w, f, t;     // position, velocity, spin; force and torque of the last evaluation
  std::vector<double> r, inv_m, inv_i, m;
  std::vector<int> sp;                 // species
  std::vector<std::uint8_t> flags;     // ParticleFlag bits
  std::vector<Vec3> vp, wp;            // predicted v(t+dt), w(t+dt) for the dashpots (world_step.cpp)
  std::vector<Vec3> x_build;           // positions at the last list build (displacements are measured from them)
  std::vector<Vec3> f_ext;             // empty unless a body force was set

  [[nodiscard]] std::size_t size() const { return x.size(); }
  // Not frozen and not removed: integrated, and given body forces and wall contacts.
  [[nodiscard]] bool live(std::size_t p) const { return !(flags[p] & (kFrozen | kRemoved)); }

  // Appends a particle to every array (zero force and torque, built at x; vp and wp are sized by
  // the step).
  void add(const Vec3& x0, const Vec3& v0, const Vec3& w0, double radius, double mass, double inv_mass,
           double inv_inertia, int species, std::uint8_t flag_bits) {
    x.push_back(x0);
    v.push_back(v0);
    w.push_back(w0);
    f.push_back(Vec3::Zero());
    t.push_back(Vec3::Zero());
    r.push_back(radius);
    m.push_back(mass);
    inv_m.push_back(inv_mass);
    inv_i.push_back(inv_inertia);
    sp.push_back(species);
    flags.push_back(flag_bits);
    x_build.push_back(x0);
    if (!f_ext.empty()) f_ext.push_back(Vec3::Zero());
  }
  // Sets `flag` (kFrozen or kRemoved) on particle p and stops it: zero velocities, zero inverse
  // mass and inertia, so that the kicks leave it at rest.
  void pin(std::size_t p, std::uint8_t flag) {
    flags[p] |= flag;
    v[p].setZero();
    w[p].setZero();
    inv_m[p] = 0.0;
    inv_i[p] = 0.0;
  }
};

}  // namespace admix::dem
