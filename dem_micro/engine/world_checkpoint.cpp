// SPDX-License-Identifier: MIT
// Checkpoints of a World: the dynamic state bit for bit (positions, velocities, spins, the forces
// of the last evaluation, flags, bodies with their wrenches, the neighbour list with its contact
// histories and watched pairs, wall contact histories, wall work, removed particles, time and
// step), so that a world built again from the same definition and particles and given this state
// continues exactly as the original would (same list, same sum order, same bits).
#include "dem_micro/engine/byte_archive.hpp"
#include "dem_micro/engine/world.hpp"

#include <sstream>

namespace admix::dem {
namespace {

constexpr std::uint64_t kMagic = 0x61646d6978776c64ULL;  // "admixwld"
constexpr std::uint32_t kVersion = 1;

void put_history(ByteWriter& w, const std::vector<ContactHistory>& h) {
  std::vector<double> xi, a, s;
  std::vector<std::uint8_t> touching;
  for (const ContactHistory& c : h) {
    xi.insert(xi.end(), {c.xi.x(), c.xi.y(), c.xi.z()});
    a.push_back(c.a);
    s.push_back(c.s);
    touching.push_back(c.touching ? 1 : 0);
  }
  w.put(xi);
  w.put(a);
  w.put(s);
  w.put(touching);
}

std::vector<ContactHistory> get_history(ByteReader& r) {
  const auto xi = r.get<std::vector<double>>();
  const auto a = r.get<std::vector<double>>();
  const auto s = r.get<std::vector<double>>();
  const auto touching = r.get<std::vector<std::uint8_t>>();
  if (xi.size() != 3 * a.size() || s.size() != a.size() || touching.size() != a.size())
    throw std::invalid_argument("checkpoint: inconsistent contact histories");
  std::vector<ContactHistory> h(a.size());
  for (std::size_t k = 0; k < h.size(); ++k) {
    h[k].xi = Vec3(xi[3 * k], xi[3 * k + 1], xi[3 * k + 2]);
    h[k].a = a[k];
    h[k].s = s[k];
    h[k].touching = touching[k] != 0;
  }
  return h;
}

void put_vec3s(ByteWriter& w, const std::vector<Vec3>& v) {
  std::vector<double> flat;
  flat.reserve(3 * v.size());
  for (const Vec3& x : v) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
  w.put(flat);
}

void get_vec3s(ByteReader& r, std::vector<Vec3>& v, std::size_t n, const char* what) {
  const auto flat = r.get<std::vector<double>>();
  if (flat.size() != 3 * n) throw std::invalid_argument(std::string("checkpoint: wrong number of ") + what);
  v.resize(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = Vec3(flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]);
}

}  // namespace

std::vector<std::uint8_t> World::save_state() const {
  ByteWriter w;
  w.put(kMagic);
  w.put(kVersion);
  w.put(static_cast<std::uint64_t>(pa_.size()));
  w.put(static_cast<std::uint64_t>(book_.bodies.size()));
  w.put(static_cast<std::uint64_t>(def_.walls.size()));
  w.put(time_);
  w.put(step_);
  w.put(static_cast<std::uint8_t>(forces_valid_ ? 1 : 0));
  w.put(static_cast<std::uint8_t>(list_dirty_ ? 1 : 0));
  w.put(max_overlap_peak_);
  w.put(max_overlap_step_);
  for (const auto* v : {&pa_.x, &pa_.v, &pa_.w, &pa_.f, &pa_.t, &pa_.x_build}) put_vec3s(w, *v);
  w.put(pa_.flags);
  w.put(pa_.inv_m);
  w.put(pa_.inv_i);
  for (const Body& b : book_.bodies) {
    w.put(b.state.position);
    w.put(b.state.velocity);
    w.put(b.state.orientation);
    w.put(b.state.angular_momentum);
    w.put(b.wrench.force);
    w.put(b.wrench.torque);
    w.put(static_cast<std::uint8_t>((b.frozen ? 1 : 0) | (b.removed ? 2 : 0)));
  }
  w.put(list_.offsets);
  w.put(list_.owner);
  w.put(list_.partner);
  put_history(w, list_.history);
  w.put(list_.shell_i);
  w.put(list_.shell_j);
  w.put(list_.shell_gap);
  put_vec3s(w, pairs_.f);
  w.put(pairs_.delta);
  for (const auto& h : wall_hist_) put_history(w, h);
  for (const auto& f : wall_f_) put_vec3s(w, f);
  for (const auto& d : wall_delta_) w.put(d);
  w.put(static_cast<std::uint64_t>(wall_touch_prev_.size()));
  for (const auto& t : wall_touch_prev_) w.put(t);
  w.put(wall_work_);
  w.put(static_cast<std::uint64_t>(removed_.size()));
  for (const RemovedParticle& r : removed_) {
    w.put(r.id);
    w.put(r.step);
    w.put(r.position);
  }
  w.put(static_cast<std::uint64_t>(events_.size()));
  for (const ContactEvent& e : events_) {
    w.put(e.step);
    w.put(e.i);
    w.put(e.j);
    w.put(static_cast<std::uint8_t>(e.begin ? 1 : 0));
    w.put(e.normal_speed);
  }
  return w.take();
}

void World::load_state(std::span<const std::uint8_t> bytes) {
  ByteReader r(bytes);
  if (r.get<std::uint64_t>() != kMagic) throw std::invalid_argument("checkpoint: not a world state");
  if (r.get<std::uint32_t>() != kVersion) throw std::invalid_argument("checkpoint: world state of another version");
  const auto n = r.get<std::uint64_t>();
  const auto nb = r.get<std::uint64_t>();
  const auto nw = r.get<std::uint64_t>();
  if (n != pa_.size() || nb != book_.bodies.size() || nw != def_.walls.size()) {
    std::ostringstream os;
    os << "checkpoint: it holds " << n << " particles, " << nb << " bodies and " << nw << " walls; this world has "
       << pa_.size() << ", " << book_.bodies.size() << " and " << def_.walls.size() << " (a different definition)";
    throw std::invalid_argument(os.str());
  }
  r.get(time_);
  r.get(step_);
  note_outside_change();  // the energy check takes a new reference (world.cpp)
  energy_last_check_ = step_;
  forces_valid_ = r.get<std::uint8_t>() != 0;
  list_dirty_ = r.get<std::uint8_t>() != 0;
  r.get(max_overlap_peak_);
  r.get(max_overlap_step_);
  const char* names[] = {"positions", "velocities", "spins", "forces", "torques", "build positions"};
  int k = 0;
  for (auto* v : {&pa_.x, &pa_.v, &pa_.w, &pa_.f, &pa_.t, &pa_.x_build}) get_vec3s(r, *v, n, names[k++]);
  r.get(pa_.flags);
  r.get(pa_.inv_m);
  r.get(pa_.inv_i);
  if (pa_.flags.size() != n || pa_.inv_m.size() != n || pa_.inv_i.size() != n)
    throw std::invalid_argument("checkpoint: wrong number of particle flags or masses");
  for (Body& b : book_.bodies) {
    r.get(b.state.position);
    r.get(b.state.velocity);
    r.get(b.state.orientation);
    r.get(b.state.angular_momentum);
    r.get(b.wrench.force);
    r.get(b.wrench.torque);
    const auto fl = r.get<std::uint8_t>();
    b.frozen = (fl & 1) != 0;
    b.removed = (fl & 2) != 0;
  }
  r.get(list_.offsets);
  r.get(list_.owner);
  r.get(list_.partner);
  list_.history = get_history(r);
  r.get(list_.shell_i);
  r.get(list_.shell_j);
  r.get(list_.shell_gap);
  const std::size_t np = list_.partner.size();
  if (list_.owner.size() != np || list_.history.size() != np || list_.offsets.size() != n + 1)
    throw std::invalid_argument("checkpoint: inconsistent neighbour list");
  get_vec3s(r, pairs_.f, np, "pair forces");
  r.get(pairs_.delta);
  for (auto& h : wall_hist_) h = get_history(r);
  for (auto& f : wall_f_) get_vec3s(r, f, n, "wall forces");
  for (auto& d : wall_delta_) r.get(d);
  wall_touch_prev_.resize(r.get<std::uint64_t>());
  for (auto& t : wall_touch_prev_) r.get(t);
  r.get(wall_work_);
  removed_.resize(r.get<std::uint64_t>());
  for (RemovedParticle& p : removed_) {
    r.get(p.id);
    r.get(p.step);
    r.get(p.position);
  }
  events_.resize(r.get<std::uint64_t>());
  for (ContactEvent& e : events_) {
    r.get(e.step);
    r.get(e.i);
    r.get(e.j);
    e.begin = r.get<std::uint8_t>() != 0;
    r.get(e.normal_speed);
  }
  if (!r.done()) throw std::invalid_argument("checkpoint: trailing bytes after the world state");
  // Derived per-pair data of the restored list, as rebuild() makes it.
  assign_pair_models();  // and the law the pair loop runs (a restored world has not been rebuilt)
  pairs_.state.clear();  // the pair loop's state between its stages: not evaluated since the restore
  if (uses_parallel_path()) {
    list_.build_incidence(pa_.size());
    pairs_.zero_torques(np);
  }
  plan_.stale = true;
  if (def_.options.contact_events) pairs_.take_touching(list_.history);
  for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) wall_now_[wi] = wall_state(def_.walls[wi], time_);
  // The walls' reach from the positions the displacements are measured from and the walls of now.
  if (!def_.walls.empty()) make_wall_reach(pa_.x_build);
}

}  // namespace admix::dem
