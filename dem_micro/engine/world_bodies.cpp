// SPDX-License-Identifier: MIT
// Rigid multisphere bodies in the World (docs/methods/engine.md#integration, §4). Sub-spheres are
// ordinary particles for detection and the pair law (so the hierarchical grid and the contact
// history serve them unchanged, keyed by sub-sphere), flagged kMember, with zero particle mass:
// their bodies hold mass, inertia and momentum. A step of a free body:
//   first half   F, tau of the last evaluation -> rigid_body first_half (half kick, drift, NO_SQUISH)
//                -> sub-sphere centres x + R r_k, velocities v + w x R r_k, spins w
//   forces       the pair law on every listed pair, as for spheres
//   reduce       F = sum f_k, tau = sum (c_k - x) x f_k + t_k (t_k: the torque about c_k that the
//                sphere path accumulates), plus M g; ascending sub-sphere order (deterministic)
//   second half  rigid_body second_half, then sub-sphere velocities again.
#include "dem_micro/engine/world.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace admix::dem {
namespace {

std::string body_item(std::size_t body, std::size_t sub) {
  std::ostringstream os;
  os << "add_body: body " << body << " sub-sphere " << sub;
  return os.str();
}

}  // namespace

int World::add_body(const BodyDef& b) {
  const std::size_t id = book_.bodies.size();
  const std::string what = "add_body: body " + std::to_string(id);
  if (b.species < 0 || u(b.species) >= def_.species.size())
    throw std::invalid_argument(what + ": species index " + std::to_string(b.species) + " does not exist");
  if (b.offsets.empty()) throw std::invalid_argument(what + ": no sub-spheres");
  if (b.offsets.size() != b.radii.size())
    throw std::invalid_argument(what + ": " + std::to_string(b.offsets.size()) + " offsets but " +
                                std::to_string(b.radii.size()) + " radii");
  if (!b.site_work_of_adhesion.empty() && b.site_work_of_adhesion.size() != b.radii.size())
    throw std::invalid_argument(what + ": " + std::to_string(b.site_work_of_adhesion.size()) +
                                " site energies for " + std::to_string(b.radii.size()) + " sub-spheres");
  const Species& sp = def_.species[u(b.species)];
  if (!b.site_work_of_adhesion.empty() && !(sp.work_of_adhesion > 0.0))
    throw std::invalid_argument(what + ": site energies need the species' work_of_adhesion > 0 (species '" + sp.name +
                                "')");
  for (std::size_t k = 0; k < b.radii.size(); ++k) {
    if (!(b.radii[k] > 0.0) || !std::isfinite(b.radii[k]))
      throw std::invalid_argument(body_item(id, k) + ": radius must be > 0 (got " + std::to_string(b.radii[k]) + ")");
    if (!b.offsets[k].allFinite()) throw std::invalid_argument(body_item(id, k) + ": offset must be finite");
    if (!b.site_work_of_adhesion.empty() &&
        !(b.site_work_of_adhesion[k] > 0.0 && std::isfinite(b.site_work_of_adhesion[k])))
      throw std::invalid_argument(body_item(id, k) + ": site work of adhesion must be > 0");
  }
  if (!b.position.allFinite() || !b.velocity.allFinite() || !b.omega.allFinite())
    throw std::invalid_argument(what + ": position and velocities must be finite");

  // A body of a known shape must match its template (same sub-spheres, sites, mass, inertia).
  const auto shape_it = b.shape >= 0 ? book_.shape_kinds.find(b.shape) : book_.shape_kinds.end();
  if (shape_it != book_.shape_kinds.end()) {
    const Body& t = book_.bodies[u(shape_it->second.body)];
    const std::string shape_what = what + ": shape " + std::to_string(b.shape) + " (template body " +
                                   std::to_string(shape_it->second.body) + ")";
    bool same = t.species == b.species && u(t.count) == b.radii.size() && t.state.mass == b.mass &&
                t.state.principal_inertia == b.principal_inertia;
    for (std::size_t k = 0; same && k < b.radii.size(); ++k) {
      const std::size_t p = u(t.first) + k;
      const double g = book_.site_gamma(p);
      const double gb = b.site_work_of_adhesion.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                        : b.site_work_of_adhesion[k];
      same = pa_.r[p] == b.radii[k] && t.offsets[k] == b.offsets[k] && (g == gb || (std::isnan(g) && std::isnan(gb)));
    }
    if (!same)
      throw std::invalid_argument(shape_what +
                                  ": sub-spheres, site energies, species, mass or inertia differ from the template");
  }
  const bool new_kinds = shape_it == book_.shape_kinds.end();
  const std::size_t first_kind = new_kinds ? book_.n_member_kinds : u(shape_it->second.first_kind);
  if (new_kinds) {
    if (b.shape >= 0)
      book_.shape_kinds.emplace(b.shape, BodyBook::ShapeKinds{static_cast<int>(id), static_cast<int>(first_kind)});
    book_.n_member_kinds += b.radii.size();
  }

  Body body;
  body.species = b.species;
  body.offsets = b.offsets;
  body.frozen = b.frozen;
  // make_rigid_body validates mass, inertia and the quaternion.
  body.state = make_rigid_body(b.mass, b.principal_inertia, b.position, b.orientation,
                               b.frozen ? Vec3::Zero() : b.velocity, b.frozen ? Vec3::Zero() : b.omega);
  body.first = static_cast<int>(pa_.size());
  body.count = static_cast<int>(b.radii.size());

  const std::size_t nw = def_.walls.size();
  const std::size_t ns = def_.species.size();
  for (std::size_t k = 0; k < b.radii.size(); ++k) {
    const double r = b.radii[k];
    // Placed by place_members below; no particle mass or inertia (the body holds them).
    pa_.add(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), r, 0.0, 0.0, 0.0, b.species,
            static_cast<std::uint8_t>(kMember | (b.frozen ? kFrozen : 0)));
    const double site =
        b.site_work_of_adhesion.empty() ? std::numeric_limits<double>::quiet_NaN() : b.site_work_of_adhesion[k];
    book_.add_member(static_cast<int>(id), site, static_cast<int>(first_kind + k));
    wall_row_.push_back(static_cast<int>(ns + first_kind + k));
    track_.push_back(tracks_species(b.species) ? 1 : 0);
    // Wall models of this template sub-sphere: R* = its radius, m* = the body's mass, site Gamma if any.
    for (std::size_t wi = 0; new_kinds && wi < nw; ++wi) {
      const WallDef& wall = def_.walls[wi];
      std::optional<double> gamma;
      if (!b.site_work_of_adhesion.empty()) {
        gamma = make_wall_pair_material(sp, wall.material, wall.work_of_adhesion).gamma *
                std::sqrt(b.site_work_of_adhesion[k] / sp.work_of_adhesion);
      }
      PairModel pmod;
      pmod.pm = make_wall_pair_material(sp, wall.material, wall.work_of_adhesion, gamma);
      pmod.cs = make_contact_scale(pmod.pm, r, b.mass);
      if (!(skin_ > pmod.cs.break_gap))
        throw std::invalid_argument(body_item(id, k) + ": break range (JKR: pull-off distance) on wall '" + wall.name +
                                    "' exceeds the neighbour skin");
      wall_models_.push_back(pmod);
    }
    for (std::size_t wi = 0; wi < nw; ++wi) {
      wall_hist_[wi].push_back(ContactHistory{});
      wall_f_[wi].push_back(Vec3::Zero());
      wall_delta_[wi].push_back(0.0);
      if (moving_walls_) wall_power_[wi].push_back(0.0);
    }
  }
  book_.bodies.push_back(std::move(body));
  place_members(book_.bodies.back());
  const std::size_t p_first = u(book_.bodies.back().first);
  const std::size_t p_end = p_first + b.radii.size();
  for (std::size_t p = p_first; p < p_end; ++p) pa_.x_build[p] = pa_.x[p];

  // Size levels must cover the sub-sphere radii.
  std::vector<double> radii;
  for (const Species& s : def_.species) radii.push_back(s.radius);
  for (std::size_t p = 0; p < pa_.r.size(); ++p) {
    if (pa_.flags[p] & kMember) radii.push_back(pa_.r[p]);
  }
  list_.set_levels(radii, skin_);
  list_dirty_ = true;
  forces_valid_ = false;
  // The time step's speed bound sees the sub-spheres' initial velocities (v + w x r).
  for (std::size_t p = p_first; p < p_end; ++p) note_initial_velocity(pa_.v[p]);
  note_outside_change();
  return static_cast<int>(id);
}

World::PairModel World::make_pair_model(std::size_t i, std::size_t j) const {
  const std::size_t ns = def_.species.size();
  // Species-pair material (validated once in the constructor), then the sub-sphere geometry.
  PairModel mod = models_[((u(pa_.sp[i]) * ns + u(pa_.sp[j])) * 2) * 2];
  auto effective_mass = [&](std::size_t p) {
    if (pa_.flags[p] & kFrozen) return std::numeric_limits<double>::infinity();
    return (pa_.flags[p] & kMember) ? book_.bodies[u(book_.body_of[p])].state.mass : pa_.m[p];
  };
  auto site_factor = [&](std::size_t p) {
    if (!(pa_.flags[p] & kMember)) return 1.0;
    const double g = book_.site_gamma(p);
    return std::isnan(g) ? 1.0 : std::sqrt(g / def_.species[u(pa_.sp[p])].work_of_adhesion);
  };
  mod.pm.gamma *= site_factor(i) * site_factor(j);
  const double mi = effective_mass(i);
  const double mj = effective_mass(j);
  const double m_star = std::isinf(mi) ? mj : (std::isinf(mj) ? mi : mi * mj / (mi + mj));
  const double R_star = pa_.r[i] * pa_.r[j] / (pa_.r[i] + pa_.r[j]);
  mod.cs = make_contact_scale(mod.pm, R_star, m_star);
  return mod;
}

Vec3 World::body_omega(int body) const { return angular_velocity(book_.bodies[u(body)].state); }

void World::place_members(Body& b, Displacements* moved) {
  const Eigen::Matrix3d R = rotation_matrix(b.state);
  const Vec3 w = angular_velocity(b.state);
  for (int k = 0; k < b.count; ++k) {
    const std::size_t p = u(b.first + k);
    const Vec3 r = R * b.offsets[u(k)];
    pa_.x[p] = b.state.position + r;
    pa_.v[p] = b.state.velocity + w.cross(r);
    pa_.w[p] = w;
    if (moved) moved->add(pa_.x[p] - pa_.x_build[p]);
  }
}

void World::set_body_pose(int body, const Vec3& position, const Eigen::Quaterniond& orientation) {
  Body& b = book_.bodies[u(body)];
  if (!position.allFinite() || !(orientation.norm() > 0.0))
    throw std::invalid_argument("set_body_pose: body " + std::to_string(body) + ": non-finite pose");
  // L is kept in the space frame; the angular velocity follows from the new orientation.
  b.state.position = position;
  b.state.orientation = orientation.normalized();
  place_members(b);
  list_dirty_ = true;
  forces_valid_ = false;
  note_outside_change();
}

void World::set_body_velocity(int body, const Vec3& velocity, const Vec3& omega) {
  Body& b = book_.bodies[u(body)];
  if (b.frozen || b.removed) return;
  if (!velocity.allFinite() || !omega.allFinite())
    throw std::invalid_argument("set_body_velocity: body " + std::to_string(body) + ": non-finite velocity");
  b.state = make_rigid_body(b.state.mass, b.state.principal_inertia, b.state.position, b.state.orientation, velocity,
                            omega);
  place_members(b);
  note_outside_change();
}

void World::set_body_frozen(int body, bool frozen) {
  Body& b = book_.bodies[u(body)];
  if (b.removed || b.frozen == frozen) return;
  b.frozen = frozen;
  if (frozen)
    b.state = make_rigid_body(b.state.mass, b.state.principal_inertia, b.state.position, b.state.orientation,
                              Vec3::Zero(), Vec3::Zero());
  for (int k = 0; k < b.count; ++k) {
    const std::size_t p = u(b.first + k);
    if (frozen) {
      pa_.pin(p, kFrozen);  // (a sub-sphere's inverse mass and inertia are zero already)
    } else {
      pa_.flags[p] &= static_cast<std::uint8_t>(~kFrozen);
    }
  }
  // Cached sub-sphere pair models hold m* of the old state (the cache key is the sub-sphere, not
  // its frozen flag): drop them all; the rebuild derives every listed pair's model again.
  const std::size_t ns = def_.species.size();
  models_.resize(ns * ns * 4);
  model_cache_.clear();
  list_dirty_ = true;
  forces_valid_ = false;
  note_outside_change();
}

void World::stage_reduce_bodies(StepContext& ctx) {
  (void)ctx;
  const bool grav = def_.options.gravity.has_value();
  for (Body& b : book_.bodies) {
    b.wrench = BodyWrench{};
    if (b.frozen || b.removed) continue;
    for (int k = 0; k < b.count; ++k) {
      const std::size_t p = u(b.first + k);
      add_sub_sphere_wrench(b.wrench, b.state, pa_.x[p], pa_.f[p], pa_.t[p]);
    }
    if (grav) b.wrench.force += b.state.mass * *def_.options.gravity;
  }
}

void World::integrate_bodies_first(StepContext& ctx, Displacements& moved) {
  const double h = 0.5 * ctx.dt;
  for (Body& b : book_.bodies) {
    if (b.frozen || b.removed) {
      // At rest where the list was built (a pose change or a freeze forces a rebuild, and a freeze
      // or an added body makes the next step start from current_velocities_as_predicted): every
      // sub-sphere's displacement is zero and its prediction the zero velocity. One zero stands for
      // them all in the displacement bounds.
      moved.add(Vec3::Zero());
      continue;
    }
    first_half(b.state, b.wrench.force, b.wrench.torque, ctx.dt);
    place_members(b, &moved);
    RigidBodyState pred = b.state;
    pred.velocity += (h / pred.mass) * b.wrench.force;
    pred.angular_momentum += h * b.wrench.torque;
    const Eigen::Matrix3d R = rotation_matrix(pred);
    const Vec3 w = angular_velocity(pred);
    for (int k = 0; k < b.count; ++k) {
      const std::size_t p = u(b.first + k);
      pa_.vp[p] = pred.velocity + w.cross(R * b.offsets[u(k)]);
      pa_.wp[p] = w;
    }
  }
}

void World::integrate_bodies_second(const StepContext& ctx) {
  for (std::size_t bi = 0; bi < book_.bodies.size(); ++bi) {
    Body& b = book_.bodies[bi];
    if (b.frozen || b.removed) continue;
    second_half(b.state, b.wrench.force, b.wrench.torque, ctx.dt);
    if (!b.state.velocity.allFinite() || !b.state.angular_momentum.allFinite()) {
      std::ostringstream os;
      os << "step " << ctx.step << ": body " << bi << " (particles " << b.first << ".." << b.first + b.count - 1
         << ") has a non-finite velocity or angular momentum";
      throw SimulationError(SimulationError::Kind::NonFinite, ctx.step, b.first, -1, -1, os.str());
    }
    const Eigen::Matrix3d R = rotation_matrix(b.state);
    const Vec3 w = angular_velocity(b.state);
    for (int k = 0; k < b.count; ++k) {
      const std::size_t p = u(b.first + k);
      pa_.v[p] = b.state.velocity + w.cross(R * b.offsets[u(k)]);
      pa_.w[p] = w;
    }
  }
}

void World::remove_body(std::size_t body, const StepContext& ctx) {
  Body& b = book_.bodies[body];
  if (b.removed) return;
  b.removed = true;
  b.state.velocity.setZero();
  b.state.angular_momentum.setZero();
  for (int k = 0; k < b.count; ++k) {
    const std::size_t p = u(b.first + k);
    if (pa_.flags[p] & kRemoved) continue;
    removed_.push_back(RemovedParticle{static_cast<int>(p), ctx.step, pa_.x[p]});
    pa_.pin(p, kRemoved);  // (a sub-sphere's inverse mass and inertia are zero already)
    for (std::size_t wi = 0; wi < wall_hist_.size(); ++wi) wall_hist_[wi][p] = ContactHistory{};
  }
}

}  // namespace admix::dem
