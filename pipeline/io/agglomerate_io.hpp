// SPDX-License-Identifier: MIT
// Stored agglomerates: the builder's result in an HDF5 group, by default /agglomerate, so that
// impact sweeps reuse one agglomerate:
//   /agglomerate            attributes: layout = "admix agglomerate", version, placement, seed,
//                           converged (0/1), compaction_capped (0/1, version 2)
//     position  double [N, 3] (m, centroid at the origin)    radius  double [N] (m)
//     contacts  int64 [C, 2] (version 2): the attached primary pairs at the end of the build,
//               stretched necks (gap between 0 and delta_C) included; positions alone cannot
//               tell an attached stretched neck from a near miss (JKR hysteresis), so without
//               this list a reload would drop them
//     initial_radius_of_gyration_m  double (version 2): of the placed gas
//     primary/{radius, density, youngs_modulus, poisson_ratio, restitution, sliding_friction,
//              rolling_friction, work_of_adhesion}           scalars, SI; primary/name string;
//     primary/contact_law string (jkr, dmt, hertz_mindlin, linear; absent in older files: jkr)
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
inline constexpr int kAgglomerateVersion = 2;  // 1 (no contacts) is still read

void write_agglomerate(H5Writer& w, const dem::Agglomerate& a, const std::string& group = kAgglomerateGroup);

// Throws std::invalid_argument (bad input, exit 2) naming the file when it cannot be opened,
// is not an admix agglomerate of version 1 or 2, or its columns are inconsistent. A version-1
// file has no contact list: contacts stays empty (the impact then counts C_0 from overlaps).
dem::Agglomerate read_agglomerate(const std::filesystem::path& file, const std::string& group = kAgglomerateGroup);

}  // namespace admix::pipeline::io
