// SPDX-License-Identifier: MIT
// The rigid multisphere bodies of a World and the bookkeeping that ties particles to them
// (docs/methods/engine.md, rigid multisphere bodies): each body's state, wrench and sub-sphere
// range, per particle its body and its ordinal among all sub-spheres, per sub-sphere its site
// work of adhesion and template kind, and the templates shared by bodies of one shape. The step
// reads it only in the body stages (place the sub-spheres, sum their wrenches, integrate) and
// when contact models are derived; the pair loop and the kicks never do, so it is kept apart
// from the per-particle arrays (particle_arrays.hpp).
#pragma once

#include "dem_micro/engine/rigid_body.hpp"

#include <cstddef>
#include <unordered_map>
#include <vector>

namespace admix::dem {

// One rigid body: its sub-spheres are particles first .. first + count - 1, at `offsets` in the
// body (principal) frame.
struct Body {
  RigidBodyState state;
  std::vector<Vec3> offsets;
  int species = 0;
  int first = 0;
  int count = 0;
  bool frozen = false;
  bool removed = false;
  BodyWrench wrench;
};

struct BodyBook {
  struct ShapeKinds {
    int body = 0;        // the first body of the shape (the template the others are checked against)
    int first_kind = 0;  // member kinds first_kind .. first_kind + count - 1
  };
  std::vector<Body> bodies;
  std::vector<int> body_of;            // per particle, -1 for a free sphere
  std::vector<int> member_ordinal;     // per particle, its index among all sub-spheres (-1: free sphere)
  std::vector<double> member_gamma;    // per sub-sphere ordinal: site Gamma (NaN: the species' value)
  std::vector<int> member_kind;        // per sub-sphere ordinal: its template sub-sphere (shared by one shape)
  std::unordered_map<int, ShapeKinds> shape_kinds;  // by shape id
  std::size_t n_member_kinds = 0;
  std::size_t n_members = 0;

  // A free sphere appended to the particles.
  void add_free() {
    body_of.push_back(-1);
    member_ordinal.push_back(-1);
  }
  // A sub-sphere of `body` appended to the particles, with its site Gamma (NaN: none) and kind.
  void add_member(int body, double gamma, int kind) {
    body_of.push_back(body);
    member_ordinal.push_back(static_cast<int>(n_members));
    member_gamma.push_back(gamma);
    member_kind.push_back(kind);
    ++n_members;
  }
  // Site Gamma and template kind of sub-sphere particle p.
  [[nodiscard]] double site_gamma(std::size_t p) const { return member_gamma[static_cast<std::size_t>(member_ordinal[p])]; }
  [[nodiscard]] int kind(std::size_t p) const { return member_kind[static_cast<std::size_t>(member_ordinal[p])]; }
};

}  // namespace admix::dem
