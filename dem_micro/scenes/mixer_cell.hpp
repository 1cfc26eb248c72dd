// SPDX-License-Identifier: MIT
// The mixer's cell and the sizes of what it holds (internal to the mixer scene): the walls of the
// Couette annulus or the vibrating cuboid, the volume a load fills, random centres inside the
// cell, and the bounding radii of carriers and agglomerates.
#pragma once

#include "dem_micro/scenes/mixer.hpp"
#include "dem_micro/scenes/seeded_random.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace admix::dem::mixer {

[[noreturn]] void fail(const std::string& what);  // std::invalid_argument("mixer: " + what)
inline std::size_t uz(int k) { return static_cast<std::size_t>(k); }
double sphere_volume(double r);

// Radius about the centroid that holds every primary of an agglomerate template (primaries of radius r).
double template_radius(const std::vector<Eigen::Vector3d>& primaries, double r);
// Radius about the centre of mass that holds every sub-sphere of a multisphere carrier.
double body_radius(const CarrierBody& c);
// Radius of the sphere of the carrier's mass at the given density.
double body_equivalent_radius(const CarrierBody& c, double density);
// Equal-probability classes of a log-normal radius: class k holds quantiles [k/K, (k+1)/K], its
// radius the class median quantile (k + 1/2)/K.
std::vector<double> size_class_radii(double median, double gsd, int classes);
// The carrier-only stand-in sphere of an agglomerate of n_primaries (MixerDef::agglomerate_packing_fraction).
double stand_in_radius(const MixerDef& d, std::size_t n_primaries);

// The cell: its volume and its walls (their motion starts at settle_time).
struct Cell {
  double volume = 0.0;
  std::vector<WallDef> walls;
};
Cell make_cell(const MixerDef& d);

// A random centre for an object of bounding radius b inside the cell.
Eigen::Vector3d random_centre(const MixerDef& d, double b, SeededStream& rng);

}  // namespace admix::dem::mixer
