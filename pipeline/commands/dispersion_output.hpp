// SPDX-License-Identifier: MIT
// The HDF5 layout of `admix dispersion` (described in dispersion_command.cpp's file comment):
// one carrier's built unit and its runs, and the units cut from a mixed blend.
#pragma once

#include "dem_micro/scenes/dispersion.hpp"
#include "dem_micro/scenes/dispersion_units.hpp"
#include "pipeline/io/h5.hpp"

#include <string>

namespace admix::pipeline::dispersion_output {

// Writes one carrier's unit and runs under g (particle snapshots under frames_prefix); returns
// the carrier's text table.
std::string write_carrier(io::H5Writer& w, const std::string& g, const std::string& frames_prefix,
                          const dem::DispersionResult& r, const dem::DispersionDef& def);

// Units cut from a blend (dispersion.units_from): per unit and [unit, speed] tables, the FPF and
// the particle snapshots.
void write_units(io::H5Writer& w, const dem::UnitDispersionResult& r, const dem::UnitDispersionDef& def);

}  // namespace admix::pipeline::dispersion_output
