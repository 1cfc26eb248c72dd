// SPDX-License-Identifier: MIT
// The wall contacts of World's step (wall_forces), the contact begin and end events of pairs and
// walls, and the work done by the moving walls.
#include "dem_micro/engine/world.hpp"

#include "dem_micro/contact/contact_kernel.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <sstream>

namespace admix::dem {
namespace {

// True only where wall_gap would give delta < -margin (apart by more than margin, or outside a
// finite wall's extent by more than margin), by a further 1e-9 r that covers any difference in
// rounding between the two evaluations. With margin 0 it lets wall_forces skip a particle
// exactly as the delta < 0 test after wall_gap did (inline, no square root, no normal); with
// margin m it holds as long as the particle and the wall have moved by less than m together
// (make_wall_reach). Anything closer, or NaN, is not apart. The in-plane extent of a plane is
// not tested (a plane counts as infinite here).
[[gnu::always_inline]] inline bool wall_clearly_apart(const WallDef& w, const WallState& s, const Vec3& x, double r,
                                                      double margin = 0.0) {
  const double eps = 1e-9 * r + margin;
  const Vec3 rel = x - s.point;
  const double axial = rel.dot(s.direction);
  if (w.kind == WallKind::Plane) return r - axial < -eps;
  if (axial < w.axial_min - eps || axial > w.axial_max + eps) return true;
  const double rho2 = (rel - axial * s.direction).squaredNorm();
  if (w.kind == WallKind::CylinderInside) {
    const double lim = w.radius - r - eps;  // delta = rho + r - R < 0 while rho < R - r
    return lim > 0.0 && rho2 < lim * lim;
  }
  const double lim = w.radius + r + eps;  // delta = R + r - rho < 0 while rho > R + r
  return rho2 > lim * lim;
}

}  // namespace

// The begin or end event of particle p's contact with wall wi. The normal speed is that of the
// centre against the wall's surface at the contact point (the sphere's spin moves its surface
// tangentially only).
ContactEvent World::wall_event(std::size_t p, std::size_t wi, std::int64_t step, bool begin) const {
  const WallState& ws = wall_now_[wi];
  const WallGap gap = wall_gap(def_.walls[wi], ws, pa_.x[p], pa_.r[p]);
  const Vec3 c = pa_.x[p] + (pa_.r[p] - 0.5 * std::max(gap.delta, -pa_.r[p])) * gap.n;
  const double vn = (pa_.v[p] - ws.surface_velocity(c)).dot(gap.n);
  return ContactEvent{step, static_cast<int>(p), -1 - static_cast<int>(wi), begin, vn};
}

// The walls a particle can reach before the next rebuild. Every test of wall_clearly_apart is
// a distance of the particle's centre to a plane, a line or a pair of planes less a constant, so
// it changes by at most |d| when the particle moves by d, and by at most
// |dp| + (|x - p| + |dp|) |de| when the wall's point moves by dp and its direction by de (the
// foot of the particle on the old line or plane moves that far on the new one). A particle
// clearly apart from a wall by the margin m at the reference (x_ref, the wall then), and not
// attached to it, is therefore still apart, and wall_forces would skip it, while
// max |d| + that wall bound < m; the particles outside a wall's reach are skipped without reading
// their history. Once the bound fails for a wall (a vibrating wall that moved, a drift beyond
// the skin that the displacement-box test allows) every particle is tested on that wall until
// the next rebuild, as before. A wall that turns about its own axis moves only by rounding.
void World::make_wall_reach(std::span<const Vec3> x_ref) {
  const std::size_t nw = def_.walls.size();
  const std::size_t n = pa_.size();
  wall_reach_margin_ = skin_ + shell_;
  wall_reach_all_ = nw > kReachWalls ? ~std::uint32_t{0} : 0;
  wall_reach_ref_.resize(nw);
  wall_reach_list_.resize(nw);
  wall_reach_.assign(n, 0);
  if (nw > kReachWalls) return;
  for (std::size_t wi = 0; wi < nw; ++wi) {
    const WallDef& w = def_.walls[wi];
    const WallState& ws = wall_now_[wi];
    WallReachRef& ref = wall_reach_ref_[wi];
    ref.point = ws.point;
    ref.direction = ws.direction;
    ref.extent = 0.0;
    std::vector<int>& list = wall_reach_list_[wi];
    list.clear();
    const ContactHistory* hist = wall_hist_[wi].data();
    // A contact whose end is not yet recorded as an event (a removed particle's) stays in reach.
    const std::uint8_t* prev = wi < wall_touch_prev_.size() && wall_touch_prev_[wi].size() == n
                                   ? wall_touch_prev_[wi].data()
                                   : nullptr;
    const auto bit = std::uint32_t{1} << wi;
    for (std::size_t p = 0; p < n; ++p) {
      if (!(pa_.flags[p] & kRemoved)) ref.extent = std::max(ref.extent, (x_ref[p] - ws.point).norm());
      if (!hist[p].touching && !(prev && prev[p]) && wall_clearly_apart(w, ws, x_ref[p], pa_.r[p], wall_reach_margin_))
        continue;
      wall_reach_[p] |= bit;
      list.push_back(static_cast<int>(p));
    }
  }
}

// The walls whose reach no longer holds (make_wall_reach) join wall_reach_all_ until the next rebuild.
void World::check_wall_reach(const StepContext& ctx) {
  const std::size_t nw = def_.walls.size();
  if (nw > kReachWalls) return;
  const double moved = std::sqrt(ctx.max_displacement2);
  for (std::size_t wi = 0; wi < nw; ++wi) {
    const auto bit = std::uint32_t{1} << wi;
    if (wall_reach_all_ & bit) continue;
    const WallReachRef& ref = wall_reach_ref_[wi];
    const WallState& ws = wall_now_[wi];
    const double dp = (ws.point - ref.point).norm();
    const double de = (ws.direction - ref.direction).norm();
    const double bound = moved + dp + (ref.extent + moved + dp) * de;
    // The relative 1e-12 covers the rounding of the bound itself. NaN fails the test.
    if (!(bound * (1.0 + 1e-12) < wall_reach_margin_)) wall_reach_all_ |= bit;
  }
}

// Particle p against wall wi, the wall's law and its sums. Out of line, so that wall_forces, which
// returns at once for the most particles (none of the walls within reach), keeps a short frame.
[[gnu::noinline]] void World::wall_contact(std::size_t p, std::size_t wi, StepContext& ctx,
                                        double& max_delta) {
  ContactHistory& h = wall_hist_[wi][p];
  const WallState& ws = wall_now_[wi];
  if (wall_clearly_apart(def_.walls[wi], ws, pa_.x[p], pa_.r[p]) && !h.touching) return;
  const WallGap g = wall_gap(def_.walls[wi], ws, pa_.x[p], pa_.r[p]);
  if (g.delta < 0.0 && !h.touching) return;
  const PairModel& mod = wall_model(wi, p);
  const double li = pa_.r[p] - 0.5 * g.delta;
  const Vec3 contact_point = pa_.x[p] + li * g.n;
  // v_rel = v_surface - (v_p + w_p x l_i n): the PairMotion form with wsum = l_i w_p.
  const Vec3 v_wall = ws.surface_velocity(contact_point);
  const PairMotion kin{
      .dv = real3(v_wall - pa_.v[p]), .wsum = real3(li * pa_.w[p]), .w_rel = real3(pa_.w[p] - ws.omega)};
  const PairMotion damp{
      .dv = real3(v_wall - pa_.vp[p]), .wsum = real3(li * pa_.wp[p]), .w_rel = real3(pa_.wp[p] - ws.omega)};
  const ContactResult res = with_law(mod.cs.law.kind, [&](auto law) {
    return contact_step<decltype(law)>(mod.pm, mod.cs, g.delta, real3(g.n), kin, damp, ctx.dt, h);
  });
  wall_delta_[wi][p] = g.delta;
  if (!res.active) {
    wall_f_[wi][p].setZero();
    if (moving_walls_) wall_power_[wi][p] = 0.0;
    return;
  }
  if (moving_walls_) wall_power_[wi][p] = res.force_on_i.dot(v_wall) + res.rolling_torque_on_i.dot(ws.omega);
  const Vec3 tq = li * g.n.cross(res.force_on_i) + res.rolling_torque_on_i;
  if (!(g.delta <= def_.options.max_overlap_fraction * mod.cs.R_star) ||
      !std::isfinite(res.force_on_i.sum() + tq.sum())) {
    std::ostringstream os;
    os.precision(9);
    os << "step " << ctx.step << ": particle " << p << " on wall '" << def_.walls[wi].name << "': "
       << (std::isfinite(g.delta) ? "runaway overlap" : "non-finite overlap") << " delta = " << g.delta << " m";
    throw SimulationError(std::isfinite(g.delta) && std::isfinite(res.force_on_i.sum())
                              ? SimulationError::Kind::RunawayOverlap
                              : SimulationError::Kind::NonFinite,
                          ctx.step, static_cast<int>(p), -1, static_cast<int>(wi), os.str());
  }
  wall_f_[wi][p] = res.force_on_i;
  if (g.delta > max_delta) max_delta = g.delta;
  pa_.f[p] += res.force_on_i;
  pa_.t[p] += tq;
}

// The walls within the particle's reach, in ascending order (the order of its force sums).
void World::wall_forces(std::size_t p, StepContext& ctx, double& max_delta) {
  if (!pa_.live(p)) return;
  const std::size_t nw = def_.walls.size();
  const std::uint32_t reach = nw > kReachWalls ? ~std::uint32_t{0} : wall_reach_[p] | wall_reach_all_;
  if (reach == 0) return;
  // Out of line too: the early return above then needs no saved registers.
  [&]() __attribute__((noinline)) {
    if (nw > kReachWalls) {
      for (std::size_t wi = 0; wi < nw; ++wi) wall_contact(p, wi, ctx, max_delta);
      return;
    }
    for (std::uint32_t m = reach; m != 0; m &= m - 1)
      wall_contact(p, static_cast<std::size_t>(std::countr_zero(m)), ctx, max_delta);
  }();
}

void World::record_pair_events(const StepContext& ctx) { collect_pair_events(0, list_.size(), ctx, events_); }

// The begin and end events of pairs [kb, ke), in pair order, appended to `out`.
void World::collect_pair_events(std::size_t kb, std::size_t ke, const StepContext& ctx, std::vector<ContactEvent>& out) {
  const ContactHistory* hist = list_.history.data();
  std::uint8_t* prev = pairs_.touch_prev.data();
  for (std::size_t k = kb; k < ke; ++k) {
    const std::uint8_t t = hist[k].touching ? 1 : 0;
    if (t == prev[k]) continue;
    prev[k] = t;
    const std::size_t i = u(list_.owner[k]);
    const std::size_t j = u(list_.partner[k]);
    if (!(track_[i] | track_[j])) continue;
    // The rotation of a sphere about its own centre moves its surface tangentially only, so the
    // normal speed at the contact point is that of the centres (of the sub-sphere for a body).
    const double vn = (pa_.v[i] - pa_.v[j]).dot(pairs_.n[k]);
    out.push_back(ContactEvent{ctx.step, static_cast<int>(i), static_cast<int>(j), t != 0, vn});
  }
}

void World::size_wall_touch_prev() {
  wall_touch_prev_.resize(def_.walls.size());
  for (std::vector<std::uint8_t>& prev : wall_touch_prev_) prev.resize(pa_.size(), 0);
}

// Events and powers change only for particles within a wall's reach (make_wall_reach): outside
// it a particle is not touching the wall, had recorded that, and its power is +0, which leaves a
// sum that starts at +0 unchanged; so the particles of the reach list, in ascending order, give
// the bits of the pass over all particles.
void World::record_wall_events_and_work(const StepContext& ctx, bool advance) {
  const std::size_t nw = def_.walls.size();
  const std::size_t n = pa_.size();
  auto over_reach = [&](std::size_t wi, auto&& visit) __attribute__((always_inline)) {
    if (nw > kReachWalls || (wall_reach_all_ & (std::uint32_t{1} << wi))) {
      for (std::size_t p = 0; p < n; ++p) visit(p);
    } else {
      for (const int p : wall_reach_list_[wi]) visit(u(p));
    }
  };
  if (def_.options.contact_events) {
    size_wall_touch_prev();
    for (std::size_t wi = 0; wi < nw; ++wi) {
      std::uint8_t* prev = wall_touch_prev_[wi].data();
      const ContactHistory* hist = wall_hist_[wi].data();
      over_reach(wi, [&](std::size_t p) __attribute__((always_inline)) {
        const std::uint8_t t = hist[p].touching ? 1 : 0;
        if (t == prev[p]) return;
        prev[p] = t;
        if (!track_[p]) return;
        events_.push_back(wall_event(p, wi, ctx.step, t != 0));
      });
    }
  }
  if (!moving_walls_ || !advance) return;
  for (std::size_t wi = 0; wi < nw; ++wi) {
    // A wall at rest: its work, which starts at +0, stays +0, so skipping the sum gives the same bits.
    if (wall_at_rest(wall_now_[wi])) continue;
    double power = 0.0;
    const double* pw = wall_power_[wi].data();
    over_reach(wi, [&](std::size_t p) __attribute__((always_inline)) {
      if (pa_.live(p)) power += pw[p];
    });
    wall_work_[wi] += power * ctx.dt;
  }
}

}  // namespace admix::dem
