// SPDX-License-Identifier: MIT
// Config keys shared by the DEM subcommands (agglomerate, impact, dispersion): the material and
// size of a sphere species, and the agglomerate builder of DESIGN.md §5, with their readers.
#pragma once

#include "dem_micro/scenes/agglomerate.hpp"
#include "pipeline/commands/command.hpp"

#include <string>

namespace admix::pipeline {

// radius, density, youngs_modulus, poisson_ratio, restitution, sliding_friction,
// rolling_friction, work_of_adhesion under `prefix`; `what` starts each key's doc.
void add_species_keys(config::Schema& s, const std::string& prefix, double radius, const std::string& what);
dem::Species read_species(const config::Config& c, const std::string& prefix);

// [primary] and [agglomerate].
void add_agglomerate_keys(config::Schema& s);
dem::AgglomerateDef read_agglomerate_def(const config::Config& c);

// Builds with a progress line on the step count.
dem::Agglomerate build_agglomerate_with_progress(const dem::AgglomerateDef& d, const CommonOptions& opts);

}  // namespace admix::pipeline
