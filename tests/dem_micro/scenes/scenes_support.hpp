// SPDX-License-Identifier: MIT
// Helpers shared by the scene tests: the 5 um drug primary of the impact tests, the small lattice
// agglomerate they shoot, and the JKR work of separation integrated by hand from the analytic
// curves (Johnson, Kendall & Roberts 1971), independent of the contact-law code.
#pragma once

#include "dem_micro/scenes/agglomerate.hpp"
#include "dem_micro/scenes/dispersion.hpp"
#include "records/collision_stats.hpp"

#include <string>

namespace admix::dem::test {

// 5 um diameter, rho 1500, E 1e8, nu 0.3, e 0.5, mu_s 0.5, Gamma 0.02 J/m^2.
Species impact_drug();

// The anchor scene's lattice construction in a 7.5 um sphere, relaxed 1000 steps (built once).
const Agglomerate& small_lattice_agglomerate();

// A small, soft, weakly adhesive dispersion unit so that the tests stay fast: 20 um carrier
// sphere (E 1 GPa), n_drug drug of 1.5 um (E 100 MPa, Gamma 0.004 J/m^2: drug near the far pole
// comes off at a few m/s, rolling friction as given), 10 GPa wall, seed 7.
DispersionDef small_dispersion_def(int n_drug, double drug_rolling_friction = 0.0);

// Every field of two collision statistics equal (rates and contact begins of every class, f(V)
// per class, cluster-size rates, exposure), as a checkpoint or restart must keep them.
void expect_same_collision_stats(const records::CollisionStats& a, const records::CollisionStats& b);

// The message validate_dispersion gives for d, or "no error".
std::string dispersion_error(const DispersionDef& d);

// W = -integral of F_ne d delta along the attached branch from a0 (delta = 0) to a_min
// (delta = -delta_C), by Simpson's rule on 20000 intervals of the contact radius.
double hand_work_of_separation(double gamma, double r_star, double e_star);

}  // namespace admix::dem::test
