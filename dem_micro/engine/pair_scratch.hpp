// SPDX-License-Identifier: MIT
// Per listed pair of the neighbour list (index k, the list's order), what the pair loop of a
// World keeps beside the list's own owner, partner and contact history: the contact model and
// law of each pair (set after a rebuild or a restore), the state, normal and elastic normal
// force handed from the first stage of the loop to the second, the results of the last
// evaluation (force, overlap: observables and the checkpoint; the two torques: the stored
// wrenches of the threaded reduction) and the touching state that contact events compare with.
// All of it is sized to the list and read by the pair loop, the events and the observables only,
// so it is kept apart from the per-particle state (particle_arrays.hpp) that the kicks read too.
#pragma once

#include "dem_micro/contact/contact_law.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace admix::dem {

struct PairScratch {
  // Pair states after the first stage of the pair loop (world_pair_loop.cpp).
  enum State : std::uint8_t { kApart = 0, kInactive = 1, kActive = 2 };

  std::vector<int> model;                    // index of the pair's contact model (World::models_)
  ContactLawKind law = ContactLawKind::Jkr;  // the law of every listed pair, unless mixed
  bool laws_mixed = false;
  // Results of the last evaluation: force on the owner (the partner gets the negative), torques
  // on both (threaded path only) and overlap delta.
  std::vector<Vec3> f, ti, tj;
  std::vector<double> delta;
  // Between the two stages of the pair loop: state, normal, elastic normal force.
  std::vector<std::uint8_t> state;
  std::vector<Vec3> n;
  std::vector<double> fne;
  std::vector<std::uint8_t> touch_prev;  // touching after the last evaluation (contact events only)

  // Before the pair loop of a list of np pairs: after a rebuild or restart (state cleared) each
  // pair counts as active until its first evaluation, which clears the stored wrench of every
  // pair that is not (World::pair_forces_body).
  void size_for_loop(std::size_t np) {
    if (state.size() == np) return;
    state.assign(np, kActive);
    n.resize(np);
    fne.resize(np);
    delta.resize(np);
  }
  // The stored torques of the threaded reduction, zero for np pairs.
  void zero_torques(std::size_t np) {
    ti.assign(np, Vec3::Zero());
    tj.assign(np, Vec3::Zero());
  }
  // The touching state each listed pair carries into the next evaluation (history is carried).
  void take_touching(const std::vector<ContactHistory>& history) {
    touch_prev.resize(history.size());
    for (std::size_t k = 0; k < history.size(); ++k) touch_prev[k] = history[k].touching ? 1 : 0;
  }
};

}  // namespace admix::dem
