// SPDX-License-Identifier: MIT
// What a mixer holds (internal to the mixer scene): its species (carrier size classes or the
// bodies' material, drug, fines, the carrier-only stand-in) and their pair overrides, the world's
// definition (walls, gravity, time step, contact events of the carriers), and the seeded random
// sequential filling of carriers, agglomerates, free drug and fines without overlaps.
#pragma once

#include "dem_micro/scenes/mixer.hpp"
#include "dem_micro/scenes/mixer_cell.hpp"

#include <vector>

namespace admix::dem::mixer {

// The species of the world and what is loaded (-1: a species the run does not have).
struct Load {
  std::vector<Species> species;
  std::vector<PairOverride> pairs;
  bool spheres = true;              // carriers are spheres (else multisphere bodies)
  int n_classes = 1;                // carrier size classes (species 0 .. n_classes - 1)
  std::vector<double> class_radius;  // per class, m
  bool with_drug = false, with_fines = false, with_stand_in = false;
  int sp_drug = -1, sp_fines = -1, sp_stand = -1;
};
Load mixer_load(const MixerDef& d);

// The world's definition: the load's species and pairs, the cell's walls, the engine options.
WorldDef mixer_world_def(const MixerDef& d, const Load& load, const Cell& cell);

// Fills the world (carriers first, then agglomerates, free drug and fines) and says who is who;
// std::invalid_argument when an object cannot be placed.
MixerLayout fill_mixer(const MixerDef& d, const Load& load, const Cell& cell, World& world);

}  // namespace admix::dem::mixer
