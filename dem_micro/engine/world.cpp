// SPDX-License-Identifier: MIT
// World set-up, particle access and observables (docs/methods/contact.md). The stepping stages are in
// world_step.cpp (the pair loop in world_pair_loop.cpp, walls and events in world_walls.cpp, the
// threaded reduce in world_threads.cpp).
#include "dem_micro/engine/world.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace admix::dem {
namespace {

void validate_time_step_options(const WorldOptions& o, double dt_rayleigh) {
  auto bad = [](const std::string& what, double got) {
    std::ostringstream os;
    os.precision(6);
    os << "world: " << what << " (got " << got << ")";
    throw std::invalid_argument(os.str());
  };
  if (!(o.dt_fraction > 0.0 && o.dt_fraction < 1.0)) bad("dt_fraction must be in (0, 1)", o.dt_fraction);
  if (!(o.dt >= 0.0) || !std::isfinite(o.dt)) bad("dt must be >= 0 (0 = chosen by the engine)", o.dt);
  if (o.dt >= dt_rayleigh) {
    std::ostringstream os;
    os.precision(6);
    os << "world: time step dt = " << o.dt << " s is not below the Rayleigh time " << dt_rayleigh
       << " s of the smallest species (give less, or dt = 0 for the engine's choice)";
    throw std::invalid_argument(os.str());
  }
  if (!(o.max_relative_speed >= 0.0) || !std::isfinite(o.max_relative_speed))
    bad("max_relative_speed must be >= 0 and finite (0 = from the initial state)", o.max_relative_speed);
  if (!(o.stroke_fraction > 0.0) || !std::isfinite(o.stroke_fraction)) bad("stroke_fraction must be > 0", o.stroke_fraction);
  if (!(o.contact_fraction > 0.0) || !std::isfinite(o.contact_fraction))
    bad("contact_fraction must be > 0", o.contact_fraction);
  if (!(o.energy_tolerance > 0.0)) bad("energy_tolerance must be > 0", o.energy_tolerance);
  if (o.energy_check_interval < 1) bad("energy_check_interval must be >= 1", static_cast<double>(o.energy_check_interval));
}

// The smallest adhesive break range, the shortest Hertz contact time at 1 m/s,
// 2.87 (m*^2 / (R* E*^2))^(1/5) (Johnson 1985, §11.4), of the Hertz-type pairs and the shortest
// contact time pi sqrt(m* / k_n) of the linear ones (undamped; damping lengthens it), over the pairs seen.
void note_speed_scales(const PairMaterial& pm, const ContactScale& cs, double& delta_c_min, double& hertz_unit,
                       double& linear_time) {
  if (cs.break_gap > 0.0) delta_c_min = std::min(delta_c_min, cs.break_gap);
  if (cs.law.kind == ContactLawKind::LinearSpringDashpot) {
    linear_time = std::min(linear_time, std::numbers::pi * std::sqrt(cs.m_star / cs.law.linear.k_n));
    return;
  }
  hertz_unit = std::min(hertz_unit, 2.87 * std::pow(cs.m_star * cs.m_star / (cs.R_star * pm.E_star * pm.E_star), 0.2));
}

// Fastest surface point of a wall over its motion: translation, plus the peak vibration velocity
// (A_i 2 pi f_i per axis), plus omega times the farthest surface point from the rotation axis (a
// cylinder's radius plus its axis' offset; a plane's outer radius, not counted when infinite).
double wall_surface_speed(const WallDef& w) {
  const WallMotion& m = w.motion;
  const Vec3 vib = (m.amplitude.array() * m.frequency.array()).matrix() * (2.0 * std::numbers::pi);
  double speed = m.velocity.norm() + vib.norm();
  if (m.angular_velocity != 0.0) {
    const Vec3 axis = m.rotation_axis.normalized();
    const Vec3 d = w.point - m.rotation_centre;
    const double offset = (d - d.dot(axis) * axis).norm();
    const double reach = w.kind != WallKind::Plane ? w.radius + offset
                         : std::isfinite(w.outer_radius) ? w.outer_radius + offset
                                                        : 0.0;
    speed += std::abs(m.angular_velocity) * reach;
  }
  return speed;
}

}  // namespace

const char* dt_bound_name(DtBound b) {
  switch (b) {
    case DtBound::Given: return "given";
    case DtBound::Rayleigh: return "rayleigh";
    case DtBound::AdhesiveStroke: return "adhesive_stroke";
    case DtBound::HertzContact: return "hertz_contact";
  }
  return "?";
}

void World::choose_time_step() {
  const WorldOptions& o = def_.options;
  constexpr double inf = std::numeric_limits<double>::infinity();
  DtBounds b;
  b.rayleigh = o.dt_fraction * dt_rayleigh_;
  b.delta_C = delta_c_adhesive_;
  b.speed = o.max_relative_speed > 0.0 ? o.max_relative_speed
                                       : std::max((v_hi_ - v_lo_).norm(), wall_speed_max_ > 0.0 ? v_max_ + wall_speed_max_ : 0.0);
  b.adhesive_stroke = b.speed > 0.0 && std::isfinite(b.delta_C) ? o.stroke_fraction * b.delta_C / b.speed : inf;
  b.hertz_contact = b.speed > 0.0 && std::isfinite(hertz_time_unit_)
                        ? o.contact_fraction * hertz_time_unit_ * std::pow(b.speed, -0.2)
                        : inf;
  if (std::isfinite(linear_time_)) b.hertz_contact = std::min(b.hertz_contact, o.contact_fraction * linear_time_);
  double dt = b.rayleigh;
  DtBound bound = DtBound::Rayleigh;
  if (b.adhesive_stroke < dt) {
    dt = b.adhesive_stroke;
    bound = DtBound::AdhesiveStroke;
  }
  if (b.hertz_contact < dt) {
    dt = b.hertz_contact;
    bound = DtBound::HertzContact;
  }
  if (o.dt > 0.0) {
    dt = o.dt;
    bound = DtBound::Given;
  }
  if (dt_read_ && dt != dt_) {
    std::ostringstream os;
    os.precision(6);
    os << "world: the time step was read as " << dt_ << " s, and a particle added since raises the expected relative "
       << "speed to " << b.speed << " m/s, which needs " << dt << " s (" << dt_bound_name(bound)
       << " bound): add the particles before reading dt(), or set WorldOptions::max_relative_speed";
    throw std::logic_error(os.str());
  }
  dt_bounds_ = b;
  dt_ = dt;
  dt_bound_ = bound;
}

void World::note_initial_velocity(const Vec3& v) {
  note_outside_change();
  if (dt_fixed_ || def_.options.max_relative_speed > 0.0 || def_.options.dt > 0.0) return;
  const Vec3 lo = v_lo_.cwiseMin(v);
  const Vec3 hi = v_hi_.cwiseMax(v);
  const double vmax = std::max(v_max_, v.norm());
  if (lo == v_lo_ && hi == v_hi_ && vmax == v_max_) return;
  v_lo_ = lo;
  v_hi_ = hi;
  v_max_ = vmax;
  choose_time_step();
}

bool World::driven() const {
  if (moving_walls_) return true;
  if (def_.options.gravity && def_.options.gravity->squaredNorm() > 0.0) return true;
  for (const Vec3& f : pa_.f_ext)
    if (f.squaredNorm() > 0.0) return true;
  return false;
}

std::int64_t World::steps_to_energy_check() const {
  if (def_.options.energy_check == EnergyCheck::Off) return std::numeric_limits<std::int64_t>::max();
  return std::max<std::int64_t>(1, energy_last_check_ + def_.options.energy_check_interval - step_);
}

void World::check_energy() {
  const WorldOptions& o = def_.options;
  if (o.energy_check == EnergyCheck::Off) return;
  if (step_ - energy_last_check_ < o.energy_check_interval) return;
  energy_last_check_ = step_;
  if (driven()) {
    energy_reference_valid_ = false;
    return;
  }
  const double ke = kinetic_energy_translational() + kinetic_energy_rotational();
  const double u_c = contact_potential_energy();
  const double e = ke + u_c;
  if (!energy_reference_valid_) {
    energy_reference_valid_ = true;
    energy_reference_ = e;
    energy_scale_ = std::abs(ke) + std::abs(u_c);
    return;
  }
  if (!(energy_scale_ > 0.0) || !(e - energy_reference_ > o.energy_tolerance * energy_scale_)) return;
  if (energy_created_.checks++ == 0) {
    energy_created_.step = step_;
    energy_created_.reference_J = energy_reference_;
    energy_created_.energy_J = e;
    energy_created_.scale_J = energy_scale_;
  }
  if (o.energy_check == EnergyCheck::Fail) {
    std::ostringstream os;
    os.precision(6);
    os << "energy created at step " << step_ << " (t = " << time_ << " s) with no drive: total energy " << e
       << " J against " << energy_reference_ << " J at the reference, a rise of "
       << 100.0 * (e - energy_reference_) / energy_scale_ << " % of its scale " << energy_scale_ << " J (dt = " << dt_
       << " s, set by the " << dt_bound_name(dt_bound_) << " bound; a smaller stroke_fraction or dt resolves the "
       << "adhesive stroke)";
    throw SimulationError(SimulationError::Kind::EnergyCreated, step_, -1, -1, -1, os.str());
  }
}

World::World(WorldDef def) : def_(std::move(def)) {
  const std::vector<Species>& species = def_.species;
  if (species.empty()) throw std::invalid_argument("world: at least one species is needed");
  const PairTable table(species, def_.pairs);  // validates every species and override
  for (const WallDef& w : def_.walls) validate_wall(w);
  const WorldOptions& o = def_.options;
  const std::size_t ns = species.size();

  // Rayleigh time of the smallest (fastest) species.
  dt_rayleigh_ = std::numeric_limits<double>::infinity();
  double r_min = std::numeric_limits<double>::infinity();
  for (const Species& s : species) {
    dt_rayleigh_ = std::min(dt_rayleigh_, admix::dem::rayleigh_time(s));
    r_min = std::min(r_min, s.radius);
  }
  validate_time_step_options(o, dt_rayleigh_);
  if (!(o.max_overlap_fraction > 0.0)) throw std::invalid_argument("world: max_overlap_fraction must be > 0");

  // Contact models per species pair and frozen state (a frozen partner has infinite mass).
  delta_c_adhesive_ = std::numeric_limits<double>::infinity();
  hertz_time_unit_ = std::numeric_limits<double>::infinity();
  linear_time_ = std::numeric_limits<double>::infinity();
  models_.assign(ns * ns * 4, PairModel{});
  double break_gap_max = 0.0;
  for (std::size_t a = 0; a < ns; ++a) {
    for (std::size_t b = 0; b < ns; ++b) {
      const Species& sa = species[a];
      const Species& sb = species[b];
      const double ma = sa.density * 4.0 / 3.0 * std::numbers::pi * std::pow(sa.radius, 3);
      const double mb = sb.density * 4.0 / 3.0 * std::numbers::pi * std::pow(sb.radius, 3);
      const double R_star = sa.radius * sb.radius / (sa.radius + sb.radius);
      const PairMaterial& pm = table.at(static_cast<int>(a), static_cast<int>(b));
      for (int fa = 0; fa < 2; ++fa) {
        for (int fb = 0; fb < 2; ++fb) {
          if (fa && fb) continue;
          const double m_star = fa ? mb : (fb ? ma : ma * mb / (ma + mb));
          PairModel& pmod = models_[((a * ns + b) * 2 + static_cast<std::size_t>(fa)) * 2 + static_cast<std::size_t>(fb)];
          pmod.pm = pm;
          pmod.cs = make_contact_scale(pm, R_star, m_star);
          break_gap_max = std::max(break_gap_max, pmod.cs.break_gap);
          note_speed_scales(pmod.pm, pmod.cs, delta_c_adhesive_, hertz_time_unit_, linear_time_);
        }
      }
    }
  }
  const std::size_t nw = def_.walls.size();
  wall_models_.assign(nw * ns, PairModel{});
  for (std::size_t wi = 0; wi < nw; ++wi) {
    const WallDef& w = def_.walls[wi];
    for (std::size_t s = 0; s < ns; ++s) {
      const Species& sp = species[s];
      const double m = sp.density * 4.0 / 3.0 * std::numbers::pi * std::pow(sp.radius, 3);
      PairModel& pmod = wall_models_[s * nw + wi];
      pmod.pm = make_wall_pair_material(sp, w.material, w.work_of_adhesion);
      pmod.cs = make_contact_scale(pmod.pm, sp.radius, m);
      break_gap_max = std::max(break_gap_max, pmod.cs.break_gap);
      note_speed_scales(pmod.pm, pmod.cs, delta_c_adhesive_, hertz_time_unit_, linear_time_);
    }
    wall_now_.push_back(wall_state(w, 0.0));
    wall_speed_max_ = std::max(wall_speed_max_, wall_surface_speed(w));
  }
  wall_hist_.resize(def_.walls.size());
  wall_f_.resize(def_.walls.size());
  wall_delta_.resize(def_.walls.size());
  wall_work_.assign(nw, 0.0);
  for (const WallDef& w : def_.walls) {
    const WallMotion& m = w.motion;
    if (m.velocity.norm() > 0.0 || m.amplitude.norm() > 0.0 || m.angular_velocity != 0.0) moving_walls_ = true;
  }
  if (moving_walls_) wall_power_.resize(nw);
  for (int s : o.event_species) {
    if (s < 0 || u(s) >= ns)
      throw std::invalid_argument("world: event species index " + std::to_string(s) + " does not exist");
  }

  choose_time_step();

  // Skin: larger than every break range, so no attached contact can be missed between rebuilds.
  skin_ = o.skin > 0.0 ? o.skin : std::max(0.4 * r_min, 2.0 * break_gap_max);
  if (!(skin_ > break_gap_max)) {
    std::ostringstream os;
    os << "world: neighbour skin " << skin_ << " m must exceed the largest break range of a contact law (JKR: "
       << "delta_C) = " << break_gap_max << " m";
    throw std::invalid_argument(os.str());
  }
  // Watch shell: by default 3 skins, so that a list of the given skin (the pairs evaluated each
  // step) lasts about as long as one of four skins, but no wider than R_min - skin, beyond which
  // the wider cells of the build cost more than the rebuilds saved (BENCHMARKS.md §2).
  shell_ = o.watch_shell < 0.0 ? std::max(0.0, std::min(3.0 * skin_, r_min - skin_)) : o.watch_shell;
  if (!std::isfinite(shell_)) throw std::invalid_argument("world: watch shell must be finite");
  std::vector<double> radii;
  for (const Species& s : species) radii.push_back(s.radius);
  list_.set_levels(radii, skin_);

  threads_ = o.threads > 0 ? o.threads : omp_get_max_threads();
  if (o.domain && !(o.domain->lo.array() < o.domain->hi.array()).all())
    throw std::invalid_argument("world: domain lo must be below hi on every axis");
  if (o.gravity && !o.gravity->allFinite()) throw std::invalid_argument("world: gravity must be finite");
}

int World::add_sphere(const SphereDef& s) {
  if (s.species < 0 || static_cast<std::size_t>(s.species) >= def_.species.size())
    throw std::invalid_argument("add_sphere: species index " + std::to_string(s.species) + " does not exist");
  if (!s.position.allFinite() || !s.velocity.allFinite() || !s.omega.allFinite())
    throw std::invalid_argument("add_sphere: position and velocities must be finite");
  const Species& sp = def_.species[u(s.species)];
  const double m = sp.density * 4.0 / 3.0 * std::numbers::pi * std::pow(sp.radius, 3);
  const double inertia = 0.4 * m * sp.radius * sp.radius;
  pa_.add(s.position, s.frozen ? Vec3::Zero() : s.velocity, s.frozen ? Vec3::Zero() : s.omega, sp.radius, m,
          s.frozen ? 0.0 : 1.0 / m, s.frozen ? 0.0 : 1.0 / inertia, s.species, s.frozen ? kFrozen : 0);
  wall_row_.push_back(s.species);
  book_.add_free();
  track_.push_back(tracks_species(s.species) ? 1 : 0);
  for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) {
    wall_hist_[wi].push_back(ContactHistory{});
    wall_f_[wi].push_back(Vec3::Zero());
    wall_delta_[wi].push_back(0.0);
    if (moving_walls_) wall_power_[wi].push_back(0.0);
  }
  list_dirty_ = true;
  forces_valid_ = false;
  note_initial_velocity(s.frozen ? Vec3::Zero() : s.velocity);
  return static_cast<int>(pa_.size() - 1);
}

void World::set_position(int id, const Vec3& x) {
  if (pa_.flags[u(id)] & kMember) throw std::invalid_argument("set_position: particle " + std::to_string(id) + " is a sub-sphere of body " + std::to_string(book_.body_of[u(id)]) + " (use set_body_pose)");
  pa_.x[u(id)] = x;
  list_dirty_ = true;
  forces_valid_ = false;
  note_outside_change();
}
void World::set_velocity(int id, const Vec3& v) {
  if (pa_.flags[u(id)] & kMember) throw std::invalid_argument("set_velocity: particle " + std::to_string(id) + " is a sub-sphere (use set_body_velocity)");
  if (is_frozen(id) || is_removed(id)) return;
  pa_.v[u(id)] = v;
  pa_.flags[u(id)] |= kVelocitySet;
  note_outside_change();
}
void World::set_omega(int id, const Vec3& w) {
  if (pa_.flags[u(id)] & kMember) throw std::invalid_argument("set_omega: particle " + std::to_string(id) + " is a sub-sphere (use set_body_velocity)");
  if (is_frozen(id) || is_removed(id)) return;
  pa_.w[u(id)] = w;
  pa_.flags[u(id)] |= kSpinSet;
  note_outside_change();
}
void World::set_frozen(int id, bool frozen) {
  const std::size_t p = u(id);
  if (pa_.flags[p] & kMember) throw std::invalid_argument("set_frozen: particle " + std::to_string(id) + " is a sub-sphere (bodies are frozen in their BodyDef)");
  if (pa_.flags[p] & kRemoved) return;
  const double inertia = 0.4 * pa_.m[p] * pa_.r[p] * pa_.r[p];
  if (frozen) {
    pa_.pin(p, kFrozen);
  } else {
    pa_.flags[p] &= static_cast<std::uint8_t>(~kFrozen);
    pa_.inv_m[p] = 1.0 / pa_.m[p];
    pa_.inv_i[p] = 1.0 / inertia;
  }
  list_dirty_ = true;
  forces_valid_ = false;
  note_outside_change();
}
void World::set_external_force(int id, const Vec3& f) {
  if (pa_.f_ext.empty()) pa_.f_ext.assign(pa_.size(), Vec3::Zero());
  pa_.f_ext[u(id)] = f;
  forces_valid_ = false;
  note_outside_change();
}

std::size_t World::species_model_index(std::size_t i, std::size_t j) const {
  const std::size_t ns = def_.species.size();
  const std::size_t fi = pa_.flags[i] & kFrozen;
  const std::size_t fj = pa_.flags[j] & kFrozen;
  return ((u(pa_.sp[i]) * ns + u(pa_.sp[j])) * 2 + fi) * 2 + fj;
}
std::size_t World::model_index(std::size_t i, std::size_t j) {
  if (!((pa_.flags[i] | pa_.flags[j]) & kMember)) return species_model_index(i, j);
  // Kind of a particle: 2 species + frozen for a free sphere, 2 n_species + ordinal for a sub-sphere.
  const std::size_t ns2 = 2 * def_.species.size();
  auto kind = [&](std::size_t p) -> std::uint64_t {
    // A sub-sphere's kind is its template sub-sphere (shared by the bodies of one shape) and its
    // frozen flag (m* of a frozen body is infinite).
    return book_.member_ordinal[p] >= 0 ? ns2 + 2 * u(book_.kind(p)) + (pa_.flags[p] & kFrozen)
                                        : 2 * u(pa_.sp[p]) + (pa_.flags[p] & kFrozen);
  };
  const std::uint64_t key = (kind(i) << 32) | kind(j);
  const auto it = model_cache_.find(key);
  if (it != model_cache_.end()) return u(it->second);
  models_.push_back(make_pair_model(i, j));
  model_cache_.emplace(key, static_cast<int>(models_.size() - 1));
  return models_.size() - 1;
}
PairMaterial World::pair_material(int id_i, int id_j) const {
  if (!((pa_.flags[u(id_i)] | pa_.flags[u(id_j)]) & kMember)) return models_[species_model_index(u(id_i), u(id_j))].pm;
  return make_pair_model(u(id_i), u(id_j)).pm;
}
ContactScale World::contact_scale(int id_i, int id_j) const {
  if (!((pa_.flags[u(id_i)] | pa_.flags[u(id_j)]) & kMember)) return models_[species_model_index(u(id_i), u(id_j))].cs;
  return make_pair_model(u(id_i), u(id_j)).cs;
}

bool World::uses_parallel_path() const {
  return threads_ > 1 && pa_.size() >= def_.options.parallel_min_particles;
}

// Sub-spheres carry m = 0 in the particle arrays; their bodies add their own share.
double World::kinetic_energy_translational() const {
  double e = 0.0;
  for (std::size_t p = 0; p < pa_.size(); ++p) e += 0.5 * pa_.m[p] * pa_.v[p].squaredNorm();
  for (const Body& b : book_.bodies) e += translational_kinetic_energy(b.state);
  return e;
}
double World::kinetic_energy_rotational() const {
  double e = 0.0;
  for (std::size_t p = 0; p < pa_.size(); ++p)
    e += 0.5 * 0.4 * pa_.m[p] * pa_.r[p] * pa_.r[p] * pa_.w[p].squaredNorm();
  for (const Body& b : book_.bodies) e += rotational_kinetic_energy(b.state);
  return e;
}
double World::contact_potential_energy() const {
  double e = 0.0;
  for (std::size_t k = 0; k < list_.size(); ++k) {
    if (!list_.history[k].touching) continue;
    const PairModel& mod = model_of_pair(k);
    e += contact_energy(mod.pm, mod.cs, pairs_.delta[k]);
  }
  for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) {
    for (std::size_t p = 0; p < pa_.size(); ++p) {
      if (!wall_hist_[wi][p].touching) continue;
      const PairModel& mod = wall_model(wi, p);
      e += contact_energy(mod.pm, mod.cs, wall_delta_[wi][p]);
    }
  }
  return e;
}
Vec3 World::linear_momentum() const {
  Vec3 P = Vec3::Zero();
  for (std::size_t p = 0; p < pa_.size(); ++p) P += pa_.m[p] * pa_.v[p];
  for (const Body& b : book_.bodies) P += b.state.mass * b.state.velocity;
  return P;
}
Vec3 World::angular_momentum(const Vec3& origin) const {
  Vec3 L = Vec3::Zero();
  for (std::size_t p = 0; p < pa_.size(); ++p) {
    L += pa_.m[p] * (pa_.x[p] - origin).cross(pa_.v[p]) + 0.4 * pa_.m[p] * pa_.r[p] * pa_.r[p] * pa_.w[p];
  }
  for (const Body& b : book_.bodies) L += b.state.mass * (b.state.position - origin).cross(b.state.velocity) + b.state.angular_momentum;
  return L;
}

std::vector<ContactInfo> World::contacts(bool touching_only) const {
  std::vector<ContactInfo> out;
  out.reserve(list_.size());
  for (std::size_t k = 0; k < list_.size(); ++k) {
    const bool touching = list_.history[k].touching;
    if (touching_only && !touching) continue;
    ContactInfo c;
    c.i = list_.owner[k];
    c.j = list_.partner[k];
    c.touching = touching;
    c.overlap = k < pairs_.delta.size() ? pairs_.delta[k] : 0.0;
    c.force_on_i = k < pairs_.f.size() ? pairs_.f[k] : Vec3::Zero();
    c.contact_radius = touching ? list_.history[k].a : 0.0;
    out.push_back(c);
  }
  return out;
}
std::size_t World::n_touching() const {
  std::size_t n = 0;
  for (const ContactHistory& h : list_.history) n += h.touching ? 1 : 0;
  return n;
}
std::vector<WallContactInfo> World::wall_contacts() const {
  std::vector<WallContactInfo> out;
  for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) {
    for (std::size_t p = 0; p < pa_.size(); ++p) {
      if (!wall_hist_[wi][p].touching) continue;
      out.push_back(WallContactInfo{static_cast<int>(wi), static_cast<int>(p), wall_delta_[wi][p], wall_f_[wi][p]});
    }
  }
  return out;
}

}  // namespace admix::dem
