// SPDX-License-Identifier: MIT
// The mixer's drive: samples, frames, collision counting and checkpoints (mixer_drive.hpp).
#include "dem_micro/scenes/mixer_drive.hpp"

#include "dem_micro/scenes/mixer_cell.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace admix::dem::mixer {
namespace {

using V3 = Eigen::Vector3d;

double total_wall_work(const World& world) {
  double work = 0.0;
  for (double w : world.wall_work()) work += w;
  return work;
}

// Kinetic energy by role (bodies once, by the role of their first sub-sphere).
void add_kinetic_energy(const World& world, const MixerLayout& L, MixerSample& s) {
  for (std::size_t p = 0; p < world.n_particles(); ++p) {
    if (world.body_of(static_cast<int>(p)) >= 0) continue;
    const double m = world.mass(static_cast<int>(p));
    const double r = world.radius(static_cast<int>(p));
    s.ke_translational[uz(L.role[p])] += 0.5 * m * world.velocity(static_cast<int>(p)).squaredNorm();
    s.ke_rotational[uz(L.role[p])] += 0.5 * 0.4 * m * r * r * world.omega(static_cast<int>(p)).squaredNorm();
  }
  for (std::size_t b = 0; b < world.n_bodies(); ++b) {
    const int role = L.role[uz(world.body_first(static_cast<int>(b)))];
    s.ke_translational[uz(role)] += translational_kinetic_energy(world.body_state(static_cast<int>(b)));
    s.ke_rotational[uz(role)] += rotational_kinetic_energy(world.body_state(static_cast<int>(b)));
  }
}

int stand_in_size(const MixerDef& d) {
  return d.agglomerates.empty() ? 0 : static_cast<int>(d.agglomerates.front().size());
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Drive::Drive(const MixerDef& d, World& world, const MixerLayout& layout, bool with_drug)
    : d_(d),
      world_(world),
      layout_(layout),
      counter_(layout, d.n_carriers, d.speed_bin_edges, d.cluster_size_edges, stand_in_size(d),
               CollisionRule{world.dt(), d.collision_gap_fraction}) {
  t_start_ = world_.time();
  world_.clear_events();
  work0_ = total_wall_work(world_);
  w_contact_ = with_drug && d.drug.work_of_adhesion > 0.0
                   ? contact_work_scale(d.drug.work_of_adhesion, 0.5 * d.drug.radius,
                                        make_pair_material(d.drug.material, d.drug.material, d.drug.work_of_adhesion).E_star)
                   : 0.0;
}

void Drive::start() {
  // Touches present when the drive starts go on into it: the counter follows them, uncounted.
  std::vector<ContactEvent> touching;
  for (const ContactInfo& c : world_.contacts(true))
    touching.push_back(ContactEvent{world_.step_count(), c.i, c.j, true, 0.0});
  for (const WallContactInfo& c : world_.wall_contacts())
    touching.push_back(ContactEvent{world_.step_count(), c.particle, -1 - c.wall, true, 0.0});
  counter_.prime(touching);
  sample(true);
  frame();
}

void Drive::sample(bool first) {
  std::vector<IndexPair> touching;
  for (const ContactInfo& c : world_.contacts(true)) touching.push_back(IndexPair{c.i, c.j});
  const std::vector<V3> pos(world_.positions().begin(), world_.positions().end());
  const MixerLayout& L = layout_;
  BlendInput in{pos, L.radius, L.role, L.carrier_of, touching, L.carrier_radius, d_.drug.radius};
  Attachment att;
  MixerSample s = measure_blend(in, d_.n_carriers, first ? 0 : c0_, &att);
  if (first) {
    c0_ = s.drug_drug;
    s.damage_ratio = 0.0;
    s.coordination_ratio = 1.0;
  }
  s.time = world_.time() - t_start_;
  s.step = world_.step_count();
  add_kinetic_energy(world_, L, s);
  s.wall_work_J = total_wall_work(world_) - work0_;
  s.stokes = (c0_ > 0 && w_contact_ > 0.0) ? s.wall_work_J / (static_cast<double>(c0_) * w_contact_) : 0.0;
  counter_.set_clusters(att);
  samples.push_back(std::move(s));
}

void Drive::frame() {
  MixerFrame f;
  f.step = world_.step_count();
  f.time = world_.time();
  f.position.assign(world_.positions().begin(), world_.positions().end());
  f.velocity.assign(world_.velocities().begin(), world_.velocities().end());
  for (std::size_t b = 0; b < world_.n_bodies(); ++b) {
    f.body_position.push_back(world_.body_state(static_cast<int>(b)).position);
    f.body_orientation.push_back(world_.body_state(static_cast<int>(b)).orientation);
  }
  const std::vector<WallDef>& walls = layout_.walls;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const WallState ws = world_.wall_state_now(static_cast<int>(w));
    f.wall_angle.push_back(ws.angle);
    f.wall_shift.push_back(ws.centre - walls[w].motion.rotation_centre);
  }
  frames.push_back(std::move(f));
}

void Drive::run(const MixerProgress& progress, const MixerCheckpoints& checkpoints) {
  const auto chunk = [&](double interval) {
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(interval / world_.dt())));
  };
  const std::int64_t drive_steps = static_cast<std::int64_t>(std::ceil(d_.mix_time / world_.dt() - 1e-9));
  const std::int64_t sample_steps = chunk(d_.sample_interval);
  const std::int64_t snap_steps = d_.snapshot_interval > 0.0 ? chunk(d_.snapshot_interval) : drive_steps;
  // The end of the drive is always sampled; a regular sample only a few steps before it (the
  // drive is not a whole number of intervals by a step or two) gives way to it.
  const std::int64_t near = std::max<std::int64_t>(1, sample_steps / 100);
  auto last_checkpoint = std::chrono::steady_clock::now();
  int samples_since = 0;
  while (done_ < drive_steps) {
    const std::int64_t next_sample = (done_ / sample_steps + 1) * sample_steps;
    const std::int64_t next_snap = (done_ / snap_steps + 1) * snap_steps;
    const std::int64_t to = std::min({next_sample, next_snap, drive_steps});
    world_.run(to - done_);
    done_ = to;
    counter_.count(world_.events());
    world_.clear_events();
    const bool sampled = done_ % sample_steps == 0 || done_ == drive_steps;
    if (sampled && done_ % sample_steps != 0 && samples.size() > 1 && world_.step_count() - samples.back().step < near)
      samples.pop_back();
    if (sampled) sample(false);
    const bool snap = done_ % snap_steps == 0 || done_ == drive_steps;
    if (snap && done_ % snap_steps != 0 && frames.size() > 1 && world_.step_count() - frames.back().step < near)
      frames.pop_back();
    if (snap) frame();
    if (progress) progress(1, elapsed(), d_.mix_time);
    if (sampled && done_ < drive_steps && checkpoints.write) {
      ++samples_since;
      if ((checkpoints.every_samples > 0 && samples_since >= checkpoints.every_samples) ||
          (checkpoints.every_wall_s > 0.0 && seconds_since(last_checkpoint) >= checkpoints.every_wall_s)) {
        ByteWriter w;
        save(w);
        checkpoints.write(w.bytes());
        last_checkpoint = std::chrono::steady_clock::now();
        samples_since = 0;
      }
    }
  }
}

records::CollisionStats Drive::collision_stats() const {
  return counter_.finish(elapsed(), d_.carrier_only ? "carrier-only" : "full");
}

}  // namespace admix::dem::mixer
