// SPDX-License-Identifier: MIT
// A two-body head-on collision integrated in the relative coordinate, for the contact-law tests:
// it checks the law independently of the engine. Velocity Verlet on r = |x_j - x_i| with
// d^2 r / dt^2 = F_on_j . n / m*; the law sees the half-step velocity (the World gives its
// dashpots the predicted v(t+dt) instead, world_step.cpp).
#pragma once

#include "dem_micro/contact/contact_law.hpp"

namespace admix::dem::test {

struct HeadOnSetup {
  PairMaterial pm;
  ContactScale cs;
  double radius_sum = 0.0;  // R_i + R_j (m)
  double speed = 0.0;       // approach speed (m/s)
  double dt = 0.0;          // time step (s)
  double max_time = 0.0;    // give up (stuck) after this time (s)
};

struct HeadOnRun {
  double restitution = 0.0;   // separation speed / approach speed (0 when stuck)
  bool stuck = false;         // still in contact and approaching again, or out of time
  double contact_time = 0.0;  // time the contact was active (s)
  double max_overlap = 0.0;   // m
  double min_force = 0.0;     // most tensile normal force on j along n (N, < 0 tensile)
  long steps = 0;
};

HeadOnRun integrate_head_on(const HeadOnSetup& s);

// The benchmark scenes' drug primary (E 100 MPa, nu 0.3, sliding friction 0.5) with restitution e,
// and the mass of a sphere of its density (1500 kg/m^3).
Material primary_material(double e);
double primary_mass(double radius);

// Hertz contact time 2.87 (m*^2 / (R* E*^2 v))^(1/5) (Johnson 1985, Contact Mechanics §11.4).
double hertz_contact_time(const PairMaterial& pm, const ContactScale& cs, double speed);

}  // namespace admix::dem::test
