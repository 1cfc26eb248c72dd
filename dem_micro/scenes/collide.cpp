// SPDX-License-Identifier: MIT
// The collide scene (see collide.hpp), built on World (dem_micro/engine/world.hpp).
// Geometry: the line of centres is z. Sphere target: target at the origin, projectile above it;
// in an impact both move (centre of mass at rest, relative speed = the requested speed), so
// m* = m_p m_t / (m_p + m_t). Wall target: the plane z = 0 with normal +z, R* = R_p, m* = m_p.
// The pair starts two steps of travel apart, so the first touch falls within the first steps
// and the approach branch (no force before touching) is crossed as it is in a real impact.
// Quasi-static drive: the target is frozen and the projectile moves at the drive speed v_d
// exactly: before each step its velocity is set to v_d - (dt/2) F/m, which cancels the first
// half kick of velocity Verlet (F is the force the step starts from), so every drift is v_d dt
// and the dashpot sees v_d. The curve is therefore displacement-controlled, as a testing machine
// with a stiff load cell would measure it; v_d follows from steps_per_stroke and is small enough
// that the dashpot adds ~1e-4 F_C or less for the verify configs.
// Automatic run length: the approach plus 200 Hertz contact times 2.87 (m*^2/(R* E*^2 v))^(1/5)
// (Johnson 1985 §11.4); a run still attached then counts as stuck.
#include "dem_micro/scenes/collide.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace admix::dem {
namespace {

constexpr double kPi = 3.14159265358979323846;

double sphere_mass(const Species& s) { return s.density * 4.0 / 3.0 * kPi * s.radius * s.radius * s.radius; }

struct PairScale {
  PairMaterial pm;
  ContactScale cs;
  JkrScale js;              // the JKR scales of the pair (break level, F_C, the sticking energy)
  double radius_sum = 0.0;  // centre distance at touch (sphere) or centre height at touch (wall)
};

// The pair's law as the engine will see it (for the run length and the reported scales).
PairScale pair_scale(const CollideDef& def, bool target_frozen) {
  validate_species(def.projectile);
  PairScale s;
  const double mp = sphere_mass(def.projectile);
  if (def.target == CollideTarget::Sphere) {
    validate_species(def.target_sphere);
    const double gamma = def.pair_work_of_adhesion.value_or(
        std::sqrt(def.projectile.work_of_adhesion * def.target_sphere.work_of_adhesion));
    s.pm = make_pair_material(def.projectile.material, def.target_sphere.material, gamma);
    const double rp = def.projectile.radius;
    const double rt = def.target_sphere.radius;
    const double mt = sphere_mass(def.target_sphere);
    s.cs = make_contact_scale(s.pm, rp * rt / (rp + rt), target_frozen ? mp : mp * mt / (mp + mt));
    s.js = make_jkr_scale(s.pm, s.cs.R_star);
    s.radius_sum = rp + rt;
  } else {
    validate_material_named(def.wall_material, def.wall_work_of_adhesion, "collide wall");
    s.pm = make_wall_pair_material(def.projectile, def.wall_material, def.wall_work_of_adhesion);
    s.cs = make_contact_scale(s.pm, def.projectile.radius, mp);
    s.js = make_jkr_scale(s.pm, s.cs.R_star);
    s.radius_sum = def.projectile.radius;
  }
  return s;
}

WorldDef world_def(const CollideDef& def) {
  WorldDef w;
  w.species.push_back(def.projectile);
  if (def.target == CollideTarget::Sphere) {
    w.species.push_back(def.target_sphere);
    if (def.pair_work_of_adhesion) {
      PairOverride o;
      o.species_a = 0;
      o.species_b = 1;
      o.work_of_adhesion = def.pair_work_of_adhesion;
      w.pairs.push_back(o);
    }
  } else {
    WallDef wall;
    wall.name = "collide wall";
    wall.kind = WallKind::Plane;
    wall.point = Vec3::Zero();
    wall.direction = Vec3::UnitZ();
    wall.material = def.wall_material;
    wall.work_of_adhesion = def.wall_work_of_adhesion;
    w.walls.push_back(wall);
  }
  w.options.dt = def.dt;
  w.options.dt_fraction = def.dt_fraction;
  w.options.stroke_fraction = def.stroke_fraction;
  w.options.contact_fraction = def.contact_fraction;
  w.options.energy_check = def.energy_check;
  return w;
}

// The pair inside a world: projectile id, target id (-1 for the wall).
struct Pair {
  int projectile = 0;
  int target = -1;
};

// Centre distance (or height above the wall), its rate, the normal force on the projectile
// (repulsive > 0) and whether the contact is attached, after the last step.
struct PairState {
  double distance = 0.0;
  double rate = 0.0;
  double force = 0.0;
  bool attached = false;
};

PairState pair_state(const World& w, const Pair& p) {
  PairState s;
  Vec3 d = w.position(p.projectile);
  Vec3 v = w.velocity(p.projectile);
  if (p.target >= 0) {
    d -= w.position(p.target);
    v -= w.velocity(p.target);
    s.attached = w.n_touching() > 0;
  } else {
    d = Vec3(0.0, 0.0, d.z());
    s.attached = !w.wall_contacts().empty();
  }
  s.distance = d.norm();
  const Vec3 n = d / s.distance;
  s.rate = v.dot(n);
  s.force = w.force(p.projectile).dot(n);
  return s;
}

double hertz_contact_time(const PairScale& s, double speed) {
  const double m = s.cs.m_star;
  return 2.87 * std::pow(m * m / (s.cs.R_star * s.pm.E_star * s.pm.E_star * speed), 0.2);
}

}  // namespace

CollisionOutcome collide(const CollideDef& def, double speed) {
  if (!(speed > 0.0) || !std::isfinite(speed)) {
    std::ostringstream os;
    os << "collide: impact speed must be positive and finite (got " << speed << " m/s)";
    throw std::invalid_argument(os.str());
  }
  const PairScale scale = pair_scale(def, false);
  WorldDef wd = world_def(def);
  wd.options.max_relative_speed = speed;  // dt is read below, before the spheres are added
  World world(std::move(wd));
  const double dt = world.dt();
  const double gap = 2.0 * speed * dt;
  Pair pair;
  SphereDef sp;
  sp.species = 0;
  if (def.target == CollideTarget::Sphere) {
    const double mp = sphere_mass(def.projectile);
    const double mt = sphere_mass(def.target_sphere);
    sp.position = Vec3(0.0, 0.0, scale.radius_sum + gap);
    sp.velocity = Vec3(0.0, 0.0, -speed * mt / (mp + mt));
    pair.projectile = world.add_sphere(sp);
    SphereDef tg;
    tg.species = 1;
    tg.velocity = Vec3(0.0, 0.0, speed * mp / (mp + mt));
    pair.target = world.add_sphere(tg);
  } else {
    sp.position = Vec3(0.0, 0.0, scale.radius_sum + gap);
    sp.velocity = Vec3(0.0, 0.0, -speed);
    pair.projectile = world.add_sphere(sp);
  }

  const double max_time = def.max_time > 0.0 ? def.max_time : gap / speed + 200.0 * hertz_contact_time(scale, speed);
  const auto max_steps = static_cast<std::int64_t>(std::ceil(max_time / dt));
  CollisionOutcome out;
  out.speed_m_s = speed;
  out.dt_s = dt;
  bool touched = false;
  bool rebounded = false;
  bool finished = false;
  // Contact time from the instants the overlap crosses the touch level (0) going in and the
  // break level (-delta_C; 0 for Hertz) going out, each interpolated linearly within its step,
  // so it does not carry the +-1 step granularity of counting attached steps.
  const double break_level = -scale.js.delta_C;
  double delta_prev = -gap;
  double t_in = 0.0;
  for (std::int64_t step = 0; step < max_steps && !finished; ++step) {
    world.step();
    const PairState s = pair_state(world, pair);
    const double delta = scale.radius_sum - s.distance;
    const double t = world.time();
    if (s.attached) {
      if (!touched) {
        t_in = delta > delta_prev ? t - dt * delta / (delta - delta_prev) : t;
      }
      touched = true;
      out.contact_time_s = t - t_in;
      out.max_overlap_m = std::max(out.max_overlap_m, delta);
      out.min_force_N = std::min(out.min_force_N, s.force);
      out.separation_overlap_m = delta;
      if (s.rate > 0.0) {
        rebounded = true;
      } else if (rebounded) {
        out.stuck = true;  // turned back while attached: it cannot leave any more
        finished = true;
      }
    } else if (touched) {
      const double frac = delta_prev > delta ? (delta_prev - break_level) / (delta_prev - delta) : 1.0;
      out.contact_time_s = (t - dt) + dt * std::clamp(frac, 0.0, 1.0) - t_in;
      out.restitution = s.rate / speed;
      finished = true;
    }
    delta_prev = delta;
  }
  if (!finished) out.stuck = true;
  if (out.stuck) out.restitution = 0.0;
  out.steps = world.stats().steps;
  out.wall_seconds = world.stats().seconds;
  out.dt_bound = world.dt_bound();
  // Nothing drives the pair: a rebound faster than the approach created energy.
  const EnergyCreation& e = world.energy_creation();
  if (e.checks > 0) {
    out.energy_created = true;
    out.energy_step = e.step;
  }
  if (out.restitution > 1.0 + kMaxRestitutionExcess) {
    out.energy_created = true;
    out.energy_step = out.energy_step >= 0 ? out.energy_step : out.steps;
    if (def.energy_check == EnergyCheck::Fail) {
      std::ostringstream os;
      os.precision(6);
      os << "collide at " << speed << " m/s: the pair rebounded with restitution " << out.restitution
         << " > 1 with no drive (energy created; separated at step " << out.steps << ", dt = " << dt << " s, "
         << dt_bound_name(out.dt_bound) << " bound): a smaller stroke_fraction or dt resolves the adhesive stroke";
      throw std::runtime_error(os.str());
    }
  }
  return out;
}

ForceOverlapCurve collide_quasi_static(const CollideDef& def, const QuasiStaticDef& q) {
  if (q.steps_per_stroke < 10) {
    throw std::invalid_argument("collide quasi-static: steps_per_stroke must be >= 10 (got " +
                                std::to_string(q.steps_per_stroke) + ")");
  }
  if (q.record_every < 1) {
    throw std::invalid_argument("collide quasi-static: record_every must be >= 1 (got " +
                                std::to_string(q.record_every) + ")");
  }
  if (q.max_overlap < 0.0 || !std::isfinite(q.max_overlap)) {
    std::ostringstream os;
    os << "collide quasi-static: max_overlap must be >= 0 (got " << q.max_overlap << " m)";
    throw std::invalid_argument(os.str());
  }
  const PairScale scale = pair_scale(def, true);
  const double delta_C = scale.js.delta_C;
  const double delta_max = q.max_overlap > 0.0 ? q.max_overlap : (delta_C > 0.0 ? 3.0 * delta_C : 1e-3 * scale.cs.R_star);
  World world(world_def(def));
  const double dt = world.dt();
  const double step_length = delta_max / q.steps_per_stroke;
  const double v_drive = step_length / dt;
  const double delta_start = -0.1 * delta_max;
  const double delta_end = -(delta_C + 0.1 * delta_max);

  Pair pair;
  SphereDef sp;
  sp.species = 0;
  sp.position = Vec3(0.0, 0.0, scale.radius_sum - delta_start);
  pair.projectile = world.add_sphere(sp);
  if (def.target == CollideTarget::Sphere) {
    SphereDef tg;
    tg.species = 1;
    tg.frozen = true;
    pair.target = world.add_sphere(tg);
  }
  const double m = world.mass(pair.projectile);

  ForceOverlapCurve out;
  out.drive_speed_m_s = v_drive;
  out.delta_C_m = delta_C;
  out.F_C_N = scale.js.F_C;
  double min_force = 0.0;
  double last_attached = std::numeric_limits<double>::quiet_NaN();
  bool broke = false;
  int phase = +1;
  std::int64_t k = 0;
  const std::int64_t max_steps = 4 * static_cast<std::int64_t>(q.steps_per_stroke) + 100;
  for (; k < max_steps; ++k) {
    const double z_rate = phase > 0 ? -v_drive : v_drive;
    const double f_z = world.force(pair.projectile).z();
    world.set_velocity(pair.projectile, Vec3(0.0, 0.0, z_rate - 0.5 * dt * f_z / m));
    world.step();
    const PairState s = pair_state(world, pair);
    const double delta = scale.radius_sum - s.distance;
    if (k % q.record_every == 0) {
      out.overlap_m.push_back(delta);
      out.force_N.push_back(s.attached ? s.force : 0.0);
      out.phase.push_back(phase);
    }
    if (phase > 0) {
      if (delta >= delta_max) phase = -1;
      continue;
    }
    if (s.attached) {
      min_force = std::min(min_force, s.force);
      last_attached = delta;
    } else {
      broke = !std::isnan(last_attached);
      if (delta <= delta_end) break;  // keep a short force-free tail after the break
    }
  }
  if (!broke) {
    std::ostringstream os;
    os << "collide quasi-static: the contact did not separate down to overlap " << delta_end << " m";
    throw std::runtime_error(os.str());
  }
  out.pull_off_force_N = -min_force;
  out.pull_off_overlap_m = last_attached;
  out.steps = k;
  return out;
}

StickingSweep find_sticking_velocity(const CollideDef& def, const StickingSweepDef& s) {
  if (!(s.v_min > 0.0 && s.v_max > s.v_min) || !std::isfinite(s.v_max)) {
    std::ostringstream os;
    os << "collide sweep: need 0 < v_min < v_max (got v_min = " << s.v_min << ", v_max = " << s.v_max << " m/s)";
    throw std::invalid_argument(os.str());
  }
  if (!(s.rel_tol > 0.0 && s.rel_tol < 1.0)) {
    std::ostringstream os;
    os << "collide sweep: rel_tol must be in (0, 1) (got " << s.rel_tol << ")";
    throw std::invalid_argument(os.str());
  }
  StickingSweep out;
  const CollisionOutcome lo_run = collide(def, s.v_min);
  const CollisionOutcome hi_run = collide(def, s.v_max);
  out.runs = {lo_run, hi_run};
  if (!lo_run.stuck || hi_run.stuck) {
    std::ostringstream os;
    os << "collide sweep: the sticking velocity is not between v_min = " << s.v_min << " m/s ("
       << (lo_run.stuck ? "sticks" : "rebounds") << ") and v_max = " << s.v_max << " m/s ("
       << (hi_run.stuck ? "sticks" : "rebounds") << ")";
    throw std::runtime_error(os.str());
  }
  double lo = s.v_min;
  double hi = s.v_max;
  for (int it = 0; it < s.max_iterations && hi - lo > s.rel_tol * hi; ++it) {
    // Geometric midpoint while the bracket spans decades, arithmetic once it is narrow.
    const double mid = hi > 4.0 * lo ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
    const CollisionOutcome r = collide(def, mid);
    out.runs.push_back(r);
    (r.stuck ? lo : hi) = mid;
  }
  out.lower_m_s = lo;
  out.upper_m_s = hi;
  out.sticking_velocity_m_s = 0.5 * (lo + hi);
  const PairScale scale = pair_scale(def, false);
  out.energy_balance_velocity_m_s = std::sqrt(std::max(-2.0 * jkr_energy(scale.pm, scale.js, 0.0), 0.0) / scale.cs.m_star);
  return out;
}

}  // namespace admix::dem
