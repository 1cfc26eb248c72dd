// SPDX-License-Identifier: MIT
// Relative-coordinate velocity Verlet for a head-on pair (see head_on_support.hpp).
#include "head_on_support.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace admix::dem::test {

Material primary_material(double e) {
  Material m;
  m.youngs_modulus = 1e8;
  m.poisson_ratio = 0.3;
  m.restitution = e;
  m.sliding_friction = 0.5;
  return m;
}

double primary_mass(double radius) { return 1500.0 * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }

HeadOnRun integrate_head_on(const HeadOnSetup& s) {
  HeadOnRun out;
  ContactHistory history;
  const Vec3 n = Vec3::UnitX();
  // Start half a step's travel before touching, so the first touch falls inside the first step.
  double r = s.radius_sum + 0.5 * s.speed * s.dt;
  double u = -s.speed;  // dr/dt = v_rel . n
  double acc = 0.0;
  bool touched = false;
  bool rebounded = false;
  const long max_steps = static_cast<long>(std::ceil(s.max_time / s.dt));
  for (long step = 0; step < max_steps; ++step) {
    const double u_half = u + 0.5 * s.dt * acc;
    r += s.dt * u_half;
    ContactKinematics k;
    k.delta = s.radius_sum - r;
    k.n = n;
    k.v_rel = u_half * n;
    const ContactResult c = evaluate_contact(s.pm, s.cs, k, s.dt, history);
    const double f_on_j = -c.force_on_i.dot(n);
    acc = f_on_j / s.cs.m_star;
    u = u_half + 0.5 * s.dt * acc;
    out.steps = step + 1;
    if (c.active) {
      touched = true;
      out.contact_time += s.dt;
      out.max_overlap = std::max(out.max_overlap, k.delta);
      out.min_force = std::min(out.min_force, f_on_j);
      if (u > 0.0) {
        rebounded = true;
      } else if (rebounded) {
        out.stuck = true;  // turned back while still attached: it will never leave
        return out;
      }
    } else if (touched) {
      out.restitution = u / s.speed;
      return out;
    }
  }
  out.stuck = true;
  return out;
}

double hertz_contact_time(const PairMaterial& pm, const ContactScale& cs, double speed) {
  return 2.87 * std::pow(cs.m_star * cs.m_star / (cs.R_star * pm.E_star * pm.E_star * speed), 0.2);
}

}  // namespace admix::dem::test
