// SPDX-License-Identifier: MIT
// Stored agglomerates (DESIGN.md §5 "Store and reuse agglomerates"): the builder's result in an
// HDF5 group, by default /agglomerate, so that impact sweeps reuse one agglomerate:
//   /agglomerate            attributes: layout = "admix agglomerate", version, placement, seed,
//                           converged (0/1)
//     position  double [N, 3] (m, centroid at the origin)    radius  double [N] (m)
//     primary/{radius, density, youngs_modulus, poisson_ratio, restitution, sliding_friction,
//              rolling_friction, work_of_adhesion}           scalars, SI; primary/name string
//     n_particles, n_contacts, steps  int64     radius_of_gyration_m, packing_fraction,
//     coordination_number, outer_radius_m, kinetic_energy_J  double
// The same primaries also go to /particles/agglomerate (H5MD, one frame) for ParaView export.
#pragma once

#include "dem_micro/scenes/agglomerate.hpp"
#include "pipeline/io/h5.hpp"

#include <filesystem>
#include <string>

namespace admix::pipeline::io {

inline constexpr const char* kAgglomerateGroup = "/agglomerate";
inline constexpr int kAgglomerateVersion = 1;

void write_agglomerate(H5Writer& w, const dem::Agglomerate& a, const std::string& group = kAgglomerateGroup);

// Throws std::invalid_argument (bad input, exit 2) naming the file when it cannot be opened,
// is not an admix agglomerate of this version, or its columns are inconsistent.
dem::Agglomerate read_agglomerate(const std::filesystem::path& file, const std::string& group = kAgglomerateGroup);

}  // namespace admix::pipeline::io
