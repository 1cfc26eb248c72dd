// SPDX-License-Identifier: MIT
// The wall contacts of World's step (wall_forces), the contact begin and end events of pairs and
// walls, and the work done by the moving walls.
#include "dem_micro/engine/world.hpp"

#include "dem_micro/contact/contact_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace admix::dem {
namespace {

// True only where wall_gap would give delta < 0 (apart, or outside a finite wall's extent), by
// a margin of 1e-9 r that covers any difference in rounding between the two evaluations: most
// particles are far from most walls, and this test (inline, no square root, no normal) lets
// wall_forces skip them exactly as the delta < 0 test after wall_gap did. Anything closer, or
// NaN, goes to wall_gap.
[[gnu::always_inline]] inline bool wall_clearly_apart(const WallDef& w, const WallState& s, const Vec3& x, double r) {
  const double eps = 1e-9 * r;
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
  const WallGap gap = wall_gap(def_.walls[wi], ws, x_[p], r_[p]);
  const Vec3 c = x_[p] + (r_[p] - 0.5 * std::max(gap.delta, -r_[p])) * gap.n;
  const double vn = (v_[p] - ws.surface_velocity(c)).dot(gap.n);
  return ContactEvent{step, static_cast<int>(p), -1 - static_cast<int>(wi), begin, vn};
}

void World::wall_forces(std::size_t p, StepContext& ctx, double& max_delta) {
  if (flags_[p] & (kFrozen | kRemoved)) return;
  for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) {
    ContactHistory& h = wall_hist_[wi][p];
    const WallState& ws = wall_now_[wi];
    if (wall_clearly_apart(def_.walls[wi], ws, x_[p], r_[p]) && !h.touching) continue;
    const WallGap g = wall_gap(def_.walls[wi], ws, x_[p], r_[p]);
    if (g.delta < 0.0 && !h.touching) continue;
    const PairModel& mod = wall_model(wi, p);
    const double li = r_[p] - 0.5 * g.delta;
    const Vec3 contact_point = x_[p] + li * g.n;
    // v_rel = v_surface - (v_p + w_p x l_i n): the PairMotion form with wsum = l_i w_p.
    const Vec3 v_wall = ws.surface_velocity(contact_point);
    const PairMotion kin{.dv = real3(v_wall - v_[p]), .wsum = real3(li * w_[p]), .w_rel = real3(w_[p] - ws.omega)};
    const PairMotion damp{.dv = real3(v_wall - vp_[p]), .wsum = real3(li * wp_[p]), .w_rel = real3(wp_[p] - ws.omega)};
    const ContactResult res = with_law(mod.cs.law.kind, [&](auto law) {
      return contact_step<decltype(law)>(mod.pm, mod.cs, g.delta, real3(g.n), kin, damp, ctx.dt, h);
    });
    wall_delta_[wi][p] = g.delta;
    if (!res.active) {
      wall_f_[wi][p].setZero();
      if (moving_walls_) wall_power_[wi][p] = 0.0;
      continue;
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
    f_[p] += res.force_on_i;
    t_[p] += tq;
  }
}

void World::record_pair_events(const StepContext& ctx) { collect_pair_events(0, list_.size(), ctx, events_); }

// The begin and end events of pairs [kb, ke), in pair order, appended to `out`.
void World::collect_pair_events(std::size_t kb, std::size_t ke, const StepContext& ctx, std::vector<ContactEvent>& out) {
  const ContactHistory* hist = list_.history.data();
  std::uint8_t* prev = pair_touch_prev_.data();
  for (std::size_t k = kb; k < ke; ++k) {
    const std::uint8_t t = hist[k].touching ? 1 : 0;
    if (t == prev[k]) continue;
    prev[k] = t;
    const std::size_t i = u(list_.owner[k]);
    const std::size_t j = u(list_.partner[k]);
    if (!(track_[i] | track_[j])) continue;
    // The rotation of a sphere about its own centre moves its surface tangentially only, so the
    // normal speed at the contact point is that of the centres (of the sub-sphere for a body).
    const double vn = (v_[i] - v_[j]).dot(pair_n_[k]);
    out.push_back(ContactEvent{ctx.step, static_cast<int>(i), static_cast<int>(j), t != 0, vn});
  }
}

void World::size_wall_touch_prev() {
  wall_touch_prev_.resize(def_.walls.size());
  for (std::vector<std::uint8_t>& prev : wall_touch_prev_) prev.resize(x_.size(), 0);
}

void World::record_wall_events_and_work(const StepContext& ctx, bool advance) {
  const std::size_t nw = def_.walls.size();
  const std::size_t n = x_.size();
  if (def_.options.contact_events) {
    size_wall_touch_prev();
    for (std::size_t wi = 0; wi < nw; ++wi) {
      std::vector<std::uint8_t>& prev = wall_touch_prev_[wi];
      for (std::size_t p = 0; p < n; ++p) {
        const std::uint8_t t = wall_hist_[wi][p].touching ? 1 : 0;
        if (t == prev[p]) continue;
        prev[p] = t;
        if (!track_[p]) continue;
        events_.push_back(wall_event(p, wi, ctx.step, t != 0));
      }
    }
  }
  if (!moving_walls_ || !advance) return;
  for (std::size_t wi = 0; wi < nw; ++wi) {
    // A wall at rest: its work, which starts at +0, stays +0, so skipping the sum gives the same bits.
    if (wall_at_rest(wall_now_[wi])) continue;
    double power = 0.0;
    const std::vector<double>& pw = wall_power_[wi];
    for (std::size_t p = 0; p < n; ++p) {
      if (!(flags_[p] & (kFrozen | kRemoved))) power += pw[p];
    }
    wall_work_[wi] += power * ctx.dt;
  }
}

}  // namespace admix::dem
