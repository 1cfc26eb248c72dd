// SPDX-License-Identifier: MIT
// The step of World as named stages (detect -> contact forces -> reduce -> integrate) that share
// one StepContext. Velocity Verlet: v(t+dt/2) = v(t) + dt/2 F(t)/m,
// x(t+dt) = x(t) + dt v(t+dt/2), forces at t+dt, v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m; the same
// for omega with I = 2/5 m R^2. The forces at t+dt need v(t+dt), which is not known yet: the
// tangential spring advances with the drift's own velocity v(t+dt/2) (xi += v_t dt is then the
// tangential displacement of the step), while the dashpots and the rolling direction see the
// prediction v(t+dt/2) + dt/2 F(t)/m, written by the first half kick (vp_, wp_). Seeing
// v(t+dt/2) instead made the dashpot act half a step late, which at 0.2 dt_R took 5-11 % off
// e = 0.1 (BENCHMARKS.md, time step section). Sub-spheres of bodies see their body's predicted
// motion (v + dt/2 F/M, L + dt/2 tau). A velocity set from outside between two steps (a driver
// that prescribes the motion) is taken as the velocity of the step: its dashpots see v(t+dt/2).
//
// Determinism: the serial path adds each pair's force to its two particles in ascending pair
// order. The parallel path splits the particles into ranges, each evaluating the pairs its
// particles own in ascending order: a particle whose pairs all belong to its own range gets the
// same sum in place; one with a pair in another range is summed after the pair loop from the
// stored wrenches, in that same order (the list's incidence table). Both give the same bits for
// any thread count.
#include "dem_micro/engine/world.hpp"

#include "dem_micro/contact/contact_kernel_pairs.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

#include <omp.h>

namespace admix::dem {
namespace {


// One pair's wrench. Contact point c = x_i + (R_i - delta/2) n, lever arms r_i = (R_i - delta/2) n
// and r_j = -(R_j - delta/2) n, so x_i + r_i = x_j + r_j and angular momentum is conserved.
struct PairWrench {
  Real3 f;
  Real3 ti;
  Real3 tj;
  double delta = 0.0;
};

// Velocities of one particle as the law needs them: half step (spring) and predicted (dashpots).
struct Motion {
  Real3 v;
  Real3 w;
  Real3 vp;
  Real3 wp;
};

// Pair states after the first stage of the pair loop (pair_state_).
enum : std::uint8_t { kApart = 0, kInactive = 1, kActive = 2 };

// Second stage of an active pair: the rest of the law and the pair's wrench.
template <class Law>
[[gnu::always_inline]] inline void pair_finish(const Real3& n, double delta, double F_ne, const Motion& mi,
                                               const Motion& mj, double ri, double rj, const PairMaterial& pm,
                                               const ContactScale& cs, double dt, ContactHistory& h,
                                               PairWrench& out) {
  const double li = ri - 0.5 * delta;
  const double lj = rj - 0.5 * delta;
  // v_rel = (v_j + w_j x r_j) - (v_i + w_i x r_i) with r_i = l_i n, r_j = -l_j n.
  const PairMotion kin{.dv = mj.v - mi.v, .wsum = lj * mj.w + li * mi.w, .w_rel = mi.w - mj.w};
  const PairMotion damp{.dv = mj.vp - mi.vp, .wsum = lj * mj.wp + li * mi.wp, .w_rel = mi.wp - mj.wp};
  const PairForces law = contact_finish<Law>(pm, cs, n, F_ne, kin, damp, dt, h);
  const Real3 nxf = cross(n, law.force_on_i);
  out.delta = delta;
  out.f = law.force_on_i;
  out.ti = li * nxf + law.rolling_torque_on_i;
  out.tj = lj * nxf - law.rolling_torque_on_i;
}

[[gnu::always_inline]] inline Motion motion_of(const Vec3& v, const Vec3& w, const Vec3& vp, const Vec3& wp) {
  return Motion{real3(v), real3(w), real3(vp), real3(wp)};
}
[[gnu::always_inline]] inline void add_to(Vec3& a, const Real3& b) {
  a.x() += b.x;
  a.y() += b.y;
  a.z() += b.z;
}
[[gnu::always_inline]] inline void sub_from(Vec3& a, const Real3& b) {
  a.x() -= b.x;
  a.y() -= b.y;
  a.z() -= b.z;
}

// The force is checked here (naming the contact); a non-finite torque can only come from a
// non-finite spin, which the velocity check of the second half kick reports by particle.
inline bool wrench_finite(const PairWrench& w) { return std::isfinite(w.f.x + w.f.y + w.f.z); }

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

// A wall at rest this step (a static plate, a moving wall before its start time) has zero surface
// velocity and spin: every term of its power is +-0.
bool wall_at_rest(const WallState& ws) { return (ws.velocity.array() == 0.0).all() && (ws.omega.array() == 0.0).all(); }

// The begin or end event of particle p's contact with wall wi. The normal speed is that of the
// centre against the wall's surface at the contact point (the sphere's spin moves its surface
// tangentially only).
ContactEvent wall_event(const WallDef& w, const WallState& ws, const Vec3& x, double r, const Vec3& v,
                        std::int64_t step, std::size_t p, std::size_t wi, bool begin) {
  const WallGap gap = wall_gap(w, ws, x, r);
  const Vec3 c = x + (r - 0.5 * std::max(gap.delta, -r)) * gap.n;
  const double vn = (v - ws.surface_velocity(c)).dot(gap.n);
  return ContactEvent{step, static_cast<int>(p), -1 - static_cast<int>(wi), begin, vn};
}

}  // namespace

StepContext World::make_context() const {
  StepContext ctx;
  ctx.dt = dt_;
  ctx.time = time_;
  ctx.step = step_;
  ctx.parallel = uses_parallel_path();
  ctx.threads = threads_;
  return ctx;
}

void World::rebuild(StepContext& ctx) {
  list_.build(NeighborInput{x_, r_, flags_, skin_, bodies_.empty() ? std::span<const int>{} : std::span<const int>(body_of_),
                            shell_});
  if (ctx.parallel) list_.build_incidence(x_.size());
  x_build_ = x_;
  const std::size_t np = list_.size();
  // The contact model of a pair is fixed between rebuilds (species and frozen flags change only
  // through calls that force a rebuild).
  pair_model_.resize(np);
  for (std::size_t k = 0; k < np; ++k) {
    pair_model_[k] = static_cast<int>(model_index(u(list_.owner[k]), u(list_.partner[k])));
  }
  // The law the pair loop is compiled for: the one law of the listed pairs, else AnyLaw.
  pair_laws_mixed_ = false;
  pair_law_ = np > 0 ? models_[u(pair_model_[0])].cs.law.kind : ContactLawKind::Jkr;
  for (std::size_t k = 1; k < np && !pair_laws_mixed_; ++k)
    pair_laws_mixed_ = models_[u(pair_model_[k])].cs.law.kind != pair_law_;
  pair_f_.assign(np, Vec3::Zero());
  pair_delta_.assign(np, 0.0);
  pair_state_.clear();  // the pairs of the new list have not been evaluated
  if (def_.options.contact_events) {
    // The touching state each listed pair carries into the next evaluation (history is carried).
    pair_touch_prev_.resize(np);
    for (std::size_t k = 0; k < np; ++k) pair_touch_prev_[k] = list_.history[k].touching ? 1 : 0;
  }
  if (ctx.parallel) {
    pair_ti_.assign(np, Vec3::Zero());
    pair_tj_.assign(np, Vec3::Zero());
  }
  list_dirty_ = false;
  ++stats_.rebuilds;
}

void World::stage_detect(StepContext& ctx) {
  const double half_skin2 = 0.25 * skin_ * skin_;
  const std::size_t n = x_.size();
  // The drift of stage_integrate_first measured the displacements since the last rebuild.
  // The list stays valid while no pair's separation has changed by the skin. With d_k the
  // displacements since the build and any common vector c, |d_j - d_i| <= 2 max_k |d_k - c|; c = 0
  // gives the usual max |d_k| <= skin/2, c = the centre of the box spanned by the d_k gives
  // "box diagonal <= skin", which also holds while everything drifts together (an agglomerate
  // flying at a target rebuilds half as often). Either bound suffices, so both are tried.
  bool need = list_dirty_ || !(ctx.max_displacement2 <= half_skin2 || ctx.displacement_box2 <= skin_ * skin_);
  if (need && !list_dirty_ && shell_ > 0.0) need = !list_still_valid(ctx);
  if (!std::isfinite(ctx.displacement2_sum) || need) {
    for (std::size_t p = 0; p < n; ++p) {
      if (x_[p].allFinite()) continue;
      std::ostringstream os;
      os << "step " << ctx.step << ": particle " << p << " has a non-finite position or velocity";
      throw SimulationError(SimulationError::Kind::NonFinite, ctx.step, static_cast<int>(p), -1, -1, os.str());
    }
  }
  if (def_.options.domain) {
    const Domain& dom = *def_.options.domain;
    for (std::size_t p = 0; p < n; ++p) {
      if (flags_[p] & kRemoved) continue;
      if ((x_[p].array() >= dom.lo.array()).all() && (x_[p].array() <= dom.hi.array()).all()) continue;
      if (dom.policy == Domain::Policy::Throw) {
        std::ostringstream os;
        os.precision(9);
        os << "step " << ctx.step << ": particle " << p;
        if (flags_[p] & kMember) os << " (a sub-sphere of body " << body_of_[p] << ")";
        os << " left the domain at (" << x_[p].x() << ", " << x_[p].y() << ", " << x_[p].z() << ") m";
        throw SimulationError(SimulationError::Kind::LeftDomain, ctx.step, static_cast<int>(p), -1, -1, os.str());
      }
      if (flags_[p] & kMember) {  // a body leaves as a whole
        remove_body(u(body_of_[p]), ctx);
        need = true;
        continue;
      }
      removed_.push_back(RemovedParticle{static_cast<int>(p), ctx.step, x_[p]});
      flags_[p] |= kRemoved;
      v_[p].setZero();
      w_[p].setZero();
      inv_m_[p] = 0.0;
      inv_i_[p] = 0.0;
      for (std::size_t wi = 0; wi < wall_hist_.size(); ++wi) wall_hist_[wi][p] = ContactHistory{};
      need = true;
    }
  }
  if (need) {
    rebuild(ctx);
    plan_.stale = true;
  }
}

// The list (pairs with a gap below the skin at the last rebuild) still holds every pair that can
// touch: a pair whose gap g was in [skin, skin + shell) is watched, and stays apart while
// |d_i - d_j| < g; every other unlisted pair had g >= skin + shell = W, and |d_i - d_j| <= 2 max|d|
// and <= the displacement box diagonal (the bounds of stage_detect), so either bound below W
// suffices. NaN fails every comparison (rebuild, and stage_detect's checks).
bool World::list_still_valid(const StepContext& ctx) const {
  const double W = skin_ + shell_;
  if (!(ctx.max_displacement2 < 0.25 * W * W || ctx.displacement_box2 < W * W)) return false;
  const std::size_t ns = list_.shell_i.size();
  auto holds = [&](std::size_t s) {
    const auto i = u(list_.shell_i[s]);
    const auto j = u(list_.shell_j[s]);
    const Vec3 dd = (x_[i] - x_build_[i]) - (x_[j] - x_build_[j]);
    const double g = list_.shell_gap[s];
    return dd.squaredNorm() < g * g;
  };
  if (ctx.parallel) {
    // Every step between rebuilds once displacements pass skin/2: split over the threads (the
    // answer, a logical and, does not depend on the order; no early exit, but a failing pair
    // means a rebuild, which costs far more).
    bool ok = true;
#pragma omp parallel for schedule(static) num_threads(ctx.threads) reduction(&& : ok)
    for (std::size_t s = 0; s < ns; ++s) ok = ok && holds(s);
    return ok;
  }
  for (std::size_t s = 0; s < ns; ++s) {
    if (!holds(s)) return false;
  }
  return true;
}

void World::throw_pair_error(std::size_t k, const StepContext& ctx) const {
  const int i = list_.owner[k];
  const int j = list_.partner[k];
  const double R_star = model_of_pair(k).cs.R_star;
  const double delta = pair_delta_[k];
  std::ostringstream os;
  os.precision(9);
  os << "step " << ctx.step << ": contact " << k << " between particles " << i << " and " << j;
  if (std::isfinite(delta) && std::isfinite(pair_f_[k].sum())) {
    os << ": runaway overlap delta = " << delta << " m > " << def_.options.max_overlap_fraction << " R* = "
       << def_.options.max_overlap_fraction * R_star << " m (time step too large or impact too fast)";
    throw SimulationError(SimulationError::Kind::RunawayOverlap, ctx.step, i, j, static_cast<int>(k), os.str());
  }
  os << ": non-finite overlap or force (delta = " << delta << " m)";
  throw SimulationError(SimulationError::Kind::NonFinite, ctx.step, i, j, static_cast<int>(k), os.str());
}

// The two reductions of the pair loop (World::pair_forces). Serial: each pair's force and torque
// are added to its owner's sums and subtracted from its partner's in place, pairs in ascending k,
// so every particle's sum runs in ascending pair order. Threaded: each pair's wrench is stored, and
// stage_reduce sums them per particle in that same order (the list's incidence table). Both give
// the same bits.
namespace {
struct SerialSum {
  static constexpr bool threaded = false;
};
struct ThreadedStore {
  static constexpr bool threaded = true;
};

// The pair loop is also compiled for AVX2 (pair_forces_avx2) and chosen at run time where the
// processor has it: three-operand instructions without the register copies of SSE2, and no FMA
// (not asked for), so each operation and its rounding are those of the SSE2 loop: the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__AVX2__)
#define ADMIX_PAIR_LOOP_AVX2 1
bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#else
#define ADMIX_PAIR_LOOP_AVX2 0
#endif
}  // namespace

template <class Law, class Reduction>
void World::pair_forces(StepContext& ctx) {
  pair_forces_body<Law, Reduction>(ctx);
}

#if ADMIX_PAIR_LOOP_AVX2
// Defined before its first use: GCC takes the target attribute of a member template only from a
// declaration that precedes the use (on a definition after it, the loop is compiled for the
// default target, as it was before this order).
template <class Law, class Reduction>
[[gnu::target("avx2")]] void World::pair_forces_avx2(StepContext& ctx) {
  pair_forces_body<Law, Reduction>(ctx);
}
#endif

void World::stage_contact_forces(StepContext& ctx) {
  const std::size_t np = list_.size();
  if (pair_state_.size() != np) {
    // After a rebuild or restart: each pair counts as active until its first evaluation, which
    // clears the stored wrench of every pair that is not (pair_forces_body).
    pair_state_.assign(np, kActive);
    pair_n_.resize(np);
    pair_fne_.resize(np);
    pair_delta_.resize(np);
  }
  if (ctx.parallel) plan_threads(ctx);
  // The pair loop compiled for the one law of the listed pairs, or for AnyLaw where they mix.
  auto run = [&](auto law) {
    using Law = decltype(law);
#if ADMIX_PAIR_LOOP_AVX2
    if (cpu_has_avx2()) {
      if (ctx.parallel) {
        pair_forces_avx2<Law, ThreadedStore>(ctx);
      } else {
        pair_forces_avx2<Law, SerialSum>(ctx);
      }
      return;
    }
#endif
    if (ctx.parallel) {
      pair_forces<Law, ThreadedStore>(ctx);
    } else {
      pair_forces<Law, SerialSum>(ctx);
    }
  };
  if (pair_laws_mixed_) {
    run(AnyLaw{});
  } else {
    with_law(pair_law_, run);
  }
}

template <class Law, class Reduction>
[[gnu::always_inline]] inline void World::pair_forces_body(StepContext& ctx) {
  const std::size_t np = list_.size();
  const std::size_t n = x_.size();
  const double dt = ctx.dt;
  const double frac = def_.options.max_overlap_fraction;
  // The pairs go in chunks of kChunk in ascending order, each chunk through both stages: stage 1
  // finds its near pairs (within touch distance, or attached) and for them the geometry and the
  // normal law; stage 2 the rest of the law for its active pairs. Stage 1's short bodies keep the
  // divisions of several pairs (the JKR solve) in flight at once; in one loop with the rest of
  // the law they were serialised behind it. Pairs go through each stage two at a time, one per
  // lane (contact_kernel_pairs.hpp: the one-pair operations per lane, so the same bits), where two
  // consecutive pairs of the stage's list share a pair model.
  constexpr std::size_t kChunk = 256;
  // The wrench of a pair that is not active is zero: it is cleared when the pair leaves the active
  // state (pair_state_ starts as active after a rebuild or restart, so every pair not active at
  // its first evaluation is cleared once), so the pairs that stay apart cost no store.
  auto clear = [&](std::size_t k) __attribute__((always_inline)) {
    pair_f_[k].setZero();
    if constexpr (Reduction::threaded) {
      pair_ti_[k].setZero();
      pair_tj_[k].setZero();
    }
  };
  // Stage 1 of one pair after its law: its state, and the active list of the chunk. An inactive
  // pair has delta < 0 unless NaN, which stage 2 would have caught, so it is caught here.
  auto settle = [&](std::size_t k, bool act, double delta, std::uint32_t* active, std::size_t& na,
                    std::size_t& bad) __attribute__((always_inline)) {
    if (act) {
      pair_state_[k] = kActive;
      active[na++] = static_cast<std::uint32_t>(k);
      return;
    }
    if (pair_state_[k] == kActive) clear(k);
    pair_state_[k] = kInactive;
    if (std::isnan(delta)) bad = std::min(bad, k);
  };
  // Stage 1 of pairs [kb, ke); returns the number of active pairs written to `active`.
  auto stage1 = [&](std::size_t kb, std::size_t ke, std::uint32_t* active, std::size_t& bad)
                    __attribute__((always_inline)) -> std::size_t {
    std::uint32_t near[kChunk];
    std::size_t nn = 0;
    for (std::size_t k = kb; k < ke; ++k) {
      const std::size_t i = u(list_.owner[k]);
      const std::size_t j = u(list_.partner[k]);
      const Real3 d = real3(x_[j]) - real3(x_[i]);
      const double rs = r_[i] + r_[j];
      // Apart and not attached: history untouched. NaN fails the test and is evaluated.
      if (dot(d, d) >= rs * rs && !list_.history[k].touching) {
        if (pair_state_[k] == kActive) clear(k);
        pair_state_[k] = kApart;
        continue;
      }
      pair_n_[k] = to_vec3(d);  // the separation, until the normal replaces it
      near[nn++] = static_cast<std::uint32_t>(k);
    }
    std::size_t na = 0;
    std::size_t q = 0;
    while (q < nn) {
      const std::size_t k0 = near[q];
      const std::size_t i0 = u(list_.owner[k0]);
      const std::size_t j0 = u(list_.partner[k0]);
      const PairModel& mod = models_[u(pair_model_[k0])];
      if (q + 1 < nn && pair_model_[near[q + 1]] == pair_model_[k0]) {
        const std::size_t k1 = near[q + 1];
        const std::size_t i1 = u(list_.owner[k1]);
        const std::size_t j1 = u(list_.partner[k1]);
        const Real3x2 d = real3x2(pair_n_[k0], pair_n_[k1]);
        const Lanes2 dist = lanes::sqrt(dot(d, d));
        const Lanes2 inv = 1.0 / dist;
        const Lanes2 delta = (Lanes2{r_[i0], r_[i1]} + Lanes2{r_[j0], r_[j1]}) - dist;
        store_lanes(inv * d, pair_n_[k0], pair_n_[k1]);
        Lanes2 F_ne{};
        const Mask2 act = contact_normal_x2<Law>(mod.pm, mod.cs, delta, list_.history[k0], list_.history[k1], F_ne);
        pair_delta_[k0] = delta[0];
        pair_delta_[k1] = delta[1];
        pair_fne_[k0] = F_ne[0];
        pair_fne_[k1] = F_ne[1];
        settle(k0, act[0] != 0, delta[0], active, na, bad);
        settle(k1, act[1] != 0, delta[1], active, na, bad);
        q += 2;
        continue;
      }
      const Real3 d = real3(pair_n_[k0]);
      const double dist = std::sqrt(dot(d, d));
      const double inv = 1.0 / dist;
      const double delta = (r_[i0] + r_[j0]) - dist;
      pair_n_[k0] = Vec3(d.x * inv, d.y * inv, d.z * inv);
      pair_delta_[k0] = delta;
      const bool act = contact_normal<Law>(mod.pm, mod.cs, delta, list_.history[k0], pair_fne_[k0]);
      settle(k0, act, delta, active, na, bad);
      ++q;
    }
    return na;
  };
  // Stage 2 of an active pair: `commit` records pair k's wrench, checks it (the lowest bad pair
  // is kept in `bad`) and reduces it as Reduction says. Serial: each pair's force and torque go
  // straight into its two particles' sums, so every particle's sum runs in ascending pair order
  // (as the threaded stage_reduce sums the stored wrenches; inactive pairs add nothing, and a sum
  // that starts at +0 is not changed by adding +-0).
  auto commit = [&](std::size_t k, const PairWrench& pw, double& max_delta, std::size_t& bad)
                    __attribute__((always_inline)) {
    pair_f_[k] = to_vec3(pw.f);
    if (!(pw.delta <= frac * models_[u(pair_model_[k])].cs.R_star) || !wrench_finite(pw)) bad = std::min(bad, k);
    if (pw.delta > max_delta) max_delta = pw.delta;
    if constexpr (Reduction::threaded) {
      // In place for the ends whose particle belongs to this range alone (plan_threads).
      const std::uint8_t mode = plan_.mode[k];
      if (mode & kStoreWrench) {
        pair_ti_[k] = to_vec3(pw.ti);
        pair_tj_[k] = to_vec3(pw.tj);
      }
      if (mode & kSumOwner) {
        const std::size_t i = u(list_.owner[k]);
        add_to(f_[i], pw.f);
        add_to(t_[i], pw.ti);
      }
      if (mode & kSumPartner) {
        const std::size_t j = u(list_.partner[k]);
        sub_from(f_[j], pw.f);
        add_to(t_[j], pw.tj);
      }
    } else {
      const std::size_t i = u(list_.owner[k]);
      const std::size_t j = u(list_.partner[k]);
      add_to(f_[i], pw.f);
      add_to(t_[i], pw.ti);
      sub_from(f_[j], pw.f);
      add_to(t_[j], pw.tj);
    }
  };
  auto one = [&](std::size_t k) __attribute__((always_inline)) {
    PairWrench pw;
    pw.delta = pair_delta_[k];
    const std::size_t i = u(list_.owner[k]);
    const std::size_t j = u(list_.partner[k]);
    const PairModel& mod = models_[u(pair_model_[k])];
    pair_finish<Law>(real3(pair_n_[k]), pw.delta, pair_fne_[k], motion_of(v_[i], w_[i], vp_[i], wp_[i]),
                     motion_of(v_[j], w_[j], vp_[j], wp_[j]), r_[i], r_[j], mod.pm, mod.cs, dt, list_.history[k], pw);
    return pw;
  };
  // Two active pairs k0, k1 of one pair model, one per lane.
  auto two = [&](std::size_t k0, std::size_t k1, PairWrench& p0, PairWrench& p1) __attribute__((always_inline)) {
    const std::size_t i0 = u(list_.owner[k0]);
    const std::size_t i1 = u(list_.owner[k1]);
    const std::size_t j0 = u(list_.partner[k0]);
    const std::size_t j1 = u(list_.partner[k1]);
    const PairModel& mod = models_[u(pair_model_[k0])];
    ContactHistory& h0 = list_.history[k0];
    ContactHistory& h1 = list_.history[k1];
    const Lanes2 delta{pair_delta_[k0], pair_delta_[k1]};
    const Lanes2 li = Lanes2{r_[i0], r_[i1]} - 0.5 * delta;
    const Lanes2 lj = Lanes2{r_[j0], r_[j1]} - 0.5 * delta;
    // v_rel = (v_j + w_j x r_j) - (v_i + w_i x r_i) with r_i = l_i n, r_j = -l_j n.
    const PairMotionx2 kin{.dv = real3x2(v_[j0], v_[j1]) - real3x2(v_[i0], v_[i1]),
                           .wsum = lj * real3x2(w_[j0], w_[j1]) + li * real3x2(w_[i0], w_[i1]),
                           .w_rel = {}};
    const Real3x2 wp_i = real3x2(wp_[i0], wp_[i1]);
    const Real3x2 wp_j = real3x2(wp_[j0], wp_[j1]);
    const PairMotionx2 damp{.dv = real3x2(vp_[j0], vp_[j1]) - real3x2(vp_[i0], vp_[i1]),
                            .wsum = lj * wp_j + li * wp_i,
                            .w_rel = wp_i - wp_j};
    const Real3x2 nv = real3x2(pair_n_[k0], pair_n_[k1]);
    const PairForcesx2 law = contact_finish_x2<Law>(
        mod.pm, mod.cs, nv, Lanes2{pair_fne_[k0], pair_fne_[k1]}, Lanes2{h0.a, h1.a}, Lanes2{h0.s, h1.s},
        real3x2(h0.xi, h1.xi), kin, damp, dt);
    store_lanes(law.xi, h0.xi, h1.xi);
    const Real3x2 nxf = cross(nv, law.force_on_i);
    store_lanes(law.force_on_i, p0.f, p1.f);
    store_lanes(li * nxf + law.rolling_torque_on_i, p0.ti, p1.ti);
    store_lanes(lj * nxf - law.rolling_torque_on_i, p0.tj, p1.tj);
    p0.delta = delta[0];
    p1.delta = delta[1];
  };
  auto stage2 = [&](const std::uint32_t* active, std::size_t na, double& max_delta, std::size_t& bad)
                    __attribute__((always_inline)) {
    std::size_t q = 0;
    while (q < na) {
      const std::size_t k0 = active[q];
      if (q + 1 < na && pair_model_[active[q + 1]] == pair_model_[k0]) {
        const std::size_t k1 = active[q + 1];
        PairWrench p0;
        PairWrench p1;
        two(k0, k1, p0, p1);
        commit(k0, p0, max_delta, bad);
        commit(k1, p1, max_delta, bad);
        q += 2;
        continue;
      }
      commit(k0, one(k0), max_delta, bad);
      ++q;
    }
  };
  // Both stages of the chunk of pairs [kb, ke) (at most kChunk); returns its lowest bad pair (np: none).
  auto chunk = [&](std::size_t kb, std::size_t ke, double& max_delta) __attribute__((always_inline)) -> std::size_t {
    std::uint32_t active[kChunk];
    std::size_t bad = np;
    const std::size_t na = stage1(kb, ke, active, bad);
    stage2(active, na, max_delta, bad);
    return bad;
  };
  double max_delta = 0.0;
  if constexpr (!Reduction::threaded) {
    for (std::size_t p = 0; p < n; ++p) {
      f_[p].setZero();
      t_[p].setZero();
    }
    // The first bad pair is reported at the end of its chunk (the lowest bad pair of the list).
    for (std::size_t kb = 0; kb < np; kb += kChunk) {
      const std::size_t bad = chunk(kb, std::min(np, kb + kChunk), max_delta);
      if (bad < np) throw_pair_error(bad, ctx);
    }
  } else {
    // Each range of plan_ zeroes its particles' sums and evaluates the pairs they own, in
    // ascending order, in chunks: both stages over a chunk, then the chunk's contact events (a
    // chunk's pairs are still in cache; no pair reads another's). No range writes another's
    // particles. The events, in pair order per range, are joined in range order by
    // stage_reduce: the serial record_pair_events' order.
    const std::size_t R = plan_.ranges();
    const int* off = list_.offsets.data();
    const bool events = def_.options.contact_events;
    if (scratch_.size() < R) scratch_.resize(R);
    std::size_t bad = np;
#pragma omp parallel num_threads(ctx.threads) reduction(max : max_delta) reduction(min : bad)
    {
      const auto T = static_cast<std::size_t>(omp_get_num_threads());
      for (auto r = static_cast<std::size_t>(omp_get_thread_num()); r < R; r += T) {
        const std::size_t lo = plan_.first[r];
        const std::size_t hi = plan_.first[r + 1];
        for (std::size_t p = lo; p < hi; ++p) {
          f_[p].setZero();
          t_[p].setZero();
        }
        std::vector<ContactEvent>& ev = scratch_[r].pair_events;
        ev.clear();
        const auto ke = static_cast<std::size_t>(off[hi]);
        for (auto kb = static_cast<std::size_t>(off[lo]); kb < ke; kb += kChunk) {
          const std::size_t kc = std::min(ke, kb + kChunk);
          bad = std::min(bad, chunk(kb, kc, max_delta));
          if (events) collect_pair_events(kb, kc, ctx, ev);
        }
      }
    }
    if (bad < np) throw_pair_error(bad, ctx);
  }
  ctx.max_overlap = max_delta;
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
        events_.push_back(wall_event(def_.walls[wi], wall_now_[wi], x_[p], r_[p], v_[p], ctx.step, p, wi, t != 0));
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

// The ranges of the threaded step, one per thread, cut where the estimated work of the pair loop,
// the reduce and the kicks is shared evenly. The weights are instruction counts of this code
// (callgrind, Couette mixer and anchor impact): per particle about 160 for the kicks and the
// reduce and 95 per wall; per owned pair 40 for the first stage of the law, and 430 more where the
// pair touches or overlaps now (the rest of the law; contacts change slowly between rebuilds).
// The split changes no bits: a particle touched by a pair of another range (a "late" one) is
// summed from stored wrenches in ascending pair order, every other one in place by its own range,
// also in ascending pair order.
void World::plan_threads(const StepContext& ctx) {
  const std::size_t n = x_.size();
  const std::size_t np = list_.size();
  const auto R = static_cast<std::size_t>(std::max(ctx.threads, 1));
  if (!plan_.stale && plan_.ranges() == R && plan_.n_particles == n && plan_.n_pairs == np) return;
  const double particle_cost = 160.0 + 95.0 * static_cast<double>(def_.walls.size());
  constexpr double kPairCost = 40.0;
  constexpr double kTouchCost = 430.0;
  const int* off = list_.offsets.data();
  const int* partner = list_.partner.data();
  const ContactHistory* hist = list_.history.data();
  auto cost = [&](std::size_t p) {
    double c = particle_cost + kPairCost * (off[p + 1] - off[p]);
    for (int k = off[p]; k < off[p + 1]; ++k) {
      const auto j = u(partner[k]);
      const double rs = r_[p] + r_[j];
      if (hist[k].touching || (x_[j] - x_[p]).squaredNorm() < rs * rs) c += kTouchCost;
    }
    return c;
  };
  double total = 0.0;
  for (std::size_t p = 0; p < n; ++p) total += cost(p);
  plan_.first.assign(R + 1, n);
  plan_.first[0] = 0;
  double acc = 0.0;
  std::size_t r = 1;
  for (std::size_t p = 0; p < n && r < R; ++p) {
    // Cut before p once the work so far reaches r / R of the total.
    while (r < R && acc >= total * static_cast<double>(r) / static_cast<double>(R)) plan_.first[r++] = p;
    acc += cost(p);
  }
  plan_.late.assign(n, 0);
  for (std::size_t q = 0; q < R; ++q) {
    const std::size_t lo = plan_.first[q];
    const std::size_t hi = plan_.first[q + 1];
    for (std::size_t k = u(off[lo]); k < u(off[hi]); ++k) {
      const auto j = u(partner[k]);
      if (j < lo || j >= hi) plan_.late[j] = 1;
    }
  }
  plan_.mode.resize(np);
  for (std::size_t k = 0; k < np; ++k) {
    const std::uint8_t li = plan_.late[u(list_.owner[k])];
    const std::uint8_t lj = plan_.late[u(partner[k])];
    plan_.mode[k] = static_cast<std::uint8_t>((li ? 0 : kSumOwner) | (lj ? 0 : kSumPartner) | (li | lj ? kStoreWrench : 0));
  }
  plan_.n_particles = n;
  plan_.n_pairs = np;
  plan_.stale = false;
}

void World::stage_reduce(StepContext& ctx) {
  const std::size_t n = x_.size();
  const bool walls = !def_.walls.empty();
  const bool ext = !f_ext_.empty();
  const bool grav = def_.options.gravity.has_value();
  double max_delta = ctx.max_overlap;
  if (!ctx.parallel) {
    const Vec3 g = grav ? *def_.options.gravity : Vec3::Zero();
    if (walls || ext || grav) {
      for (std::size_t p = 0; p < n; ++p) {
        if (walls) wall_forces(p, ctx, max_delta);
        if (ext) f_[p] += f_ext_[p];
        if (grav && !(flags_[p] & (kFrozen | kRemoved))) f_[p] += m_[p] * g;
      }
    }
    ctx.max_overlap = max_delta;
    return;
  }
  // One region over the ranges of the pair loop (plan_): each completes its particles' pair sums
  // (the late ones from the stored wrenches), adds walls and body forces, and collects the contact
  // events of the pairs they own and of their wall contacts. Joined in range order, the events
  // are those of the serial pass (pairs in list order, which is owner order, then walls by
  // particle), and the first error is that of the lowest particle, as the serial pass throws it.
  if (def_.options.contact_events) size_wall_touch_prev();
  const std::size_t R = plan_.ranges();
  if (scratch_.size() < R) scratch_.resize(R);
#pragma omp parallel num_threads(ctx.threads) reduction(max : max_delta)
  {
    const auto T = static_cast<std::size_t>(omp_get_num_threads());
    for (auto r = static_cast<std::size_t>(omp_get_thread_num()); r < R; r += T)
      reduce_range(plan_.first[r], plan_.first[r + 1], ctx, max_delta, scratch_[r]);
  }
  scratch_used_ = R;
  for (std::size_t t = 0; t < R; ++t) {
    if (scratch_[t].error) std::rethrow_exception(std::exchange(scratch_[t].error, nullptr));
  }
  if (def_.options.contact_events) {
    for (std::size_t t = 0; t < R; ++t)
      events_.insert(events_.end(), scratch_[t].pair_events.begin(), scratch_[t].pair_events.end());
    for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) {
      for (std::size_t t = 0; t < R; ++t)
        events_.insert(events_.end(), scratch_[t].wall_events[wi].begin(), scratch_[t].wall_events[wi].end());
    }
  }
  ctx.max_overlap = max_delta;
}

void World::reduce_range(std::size_t lo, std::size_t hi, StepContext& ctx, double& max_delta, ThreadScratch& s) {
  const std::size_t nw = def_.walls.size();
  const bool ext = !f_ext_.empty();
  const bool grav = def_.options.gravity.has_value();
  const Vec3 g = grav ? *def_.options.gravity : Vec3::Zero();
  const bool events = def_.options.contact_events;
  const int* off = list_.incidence_offsets.data();
  const int* inc = list_.incidence.data();
  // Raw views, so that the pushes below do not make the compiler reload every vector's data.
  struct WallView {
    const ContactHistory* hist;
    std::uint8_t* prev;
    const double* power;  // null unless the wall moves this step
  };
  std::vector<WallView> view(nw);
  for (std::size_t wi = 0; wi < nw; ++wi) {
    const bool moving = moving_walls_ && !wall_at_rest(wall_now_[wi]);
    view[wi] = WallView{wall_hist_[wi].data(), events ? wall_touch_prev_[wi].data() : nullptr,
                        moving ? wall_power_[wi].data() : nullptr};
  }
  const std::uint8_t* track = track_.data();
  s.wall_events.resize(nw);
  s.powered.resize(nw);
  for (std::size_t wi = 0; wi < nw; ++wi) {
    s.wall_events[wi].clear();
    s.powered[wi].clear();
  }
  const std::uint8_t* late = plan_.late.data();
  for (std::size_t p = lo; p < hi; ++p) {
    if (late[p]) {
      // Its pairs in ascending order, as the serial loop adds them.
      Vec3 f = Vec3::Zero();
      Vec3 t = Vec3::Zero();
      for (int e = off[p]; e < off[p + 1]; ++e) {
        const int entry = inc[e];
        const auto k = static_cast<std::size_t>(entry >> 1);
        if (entry & 1) {
          f -= pair_f_[k];
          t += pair_tj_[k];
        } else {
          f += pair_f_[k];
          t += pair_ti_[k];
        }
      }
      f_[p] = f;
      t_[p] = t;
    }
    if (nw > 0) {
      try {
        wall_forces(p, ctx, max_delta);
      } catch (...) {
        s.error = std::current_exception();
        return;
      }
    }
    const bool live = !(flags_[p] & (kFrozen | kRemoved));
    if (ext) f_[p] += f_ext_[p];
    if (grav && live) f_[p] += m_[p] * g;
    for (std::size_t wi = 0; wi < nw; ++wi) {
      const WallView& wv = view[wi];
      // The work of the moving walls sums only nonzero powers (add_wall_work_parallel).
      if (wv.power && live && wv.power[p] != 0.0) s.powered[wi].push_back(static_cast<int>(p));
      if (!events) continue;
      // As record_wall_events_and_work, for particle p.
      const std::uint8_t tc = wv.hist[p].touching ? 1 : 0;
      if (tc == wv.prev[p]) continue;
      wv.prev[p] = tc;
      if (!track[p]) continue;
      s.wall_events[wi].push_back(wall_event(def_.walls[wi], wall_now_[wi], x_[p], r_[p], v_[p], ctx.step, p, wi, tc != 0));
    }
  }
}

// The serial sum of record_wall_events_and_work runs over every particle in ascending order; a
// term of +-0 leaves a sum unchanged (x + 0 = x, and the sum starts at +0, so +0 + -0 = +0 is
// the serial result too), so summing only the nonzero terms, in the same order, gives its bits.
void World::add_wall_work_parallel(const StepContext& ctx) {
  for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) {
    if (wall_at_rest(wall_now_[wi])) continue;
    double power = 0.0;
    const std::vector<double>& pw = wall_power_[wi];
    for (std::size_t t = 0; t < scratch_used_; ++t) {
      for (const int p : scratch_[t].powered[wi]) power += pw[u(p)];
    }
    wall_work_[wi] += power * ctx.dt;
  }
}

// The first half kick and the drift of particle p (sub-spheres move with their bodies).
[[gnu::always_inline]] inline void World::kick_drift(std::size_t p, double h, double dt, Displacements& moved) {
  constexpr auto kSet = static_cast<std::uint8_t>(kVelocitySet | kSpinSet);
  if (flags_[p] & kMember) return;  // moved with its body
  const Vec3 dv = (h * inv_m_[p]) * f_[p];
  const Vec3 dw = (h * inv_i_[p]) * t_[p];
  // A velocity set from outside since the last step (a driver prescribing the motion, as the
  // quasi-static collide does each step) is the velocity of the whole step.
  const std::uint8_t set = flags_[p] & kSet;
  if (set) flags_[p] &= static_cast<std::uint8_t>(~kSet);
  v_[p] += dv;
  w_[p] += dw;
  // Predicted v(t+dt) = v(t+dt/2) + dt/2 F(t)/m for the dashpots (file comment); for a
  // prescribed velocity the dashpots see the drift's v(t+dt/2).
  vp_[p] = (set & kVelocitySet) ? v_[p] : Vec3(v_[p] + dv);
  wp_[p] = (set & kSpinSet) ? w_[p] : Vec3(w_[p] + dw);
  x_[p] += dt * v_[p];
  moved.add(x_[p] - x_build_[p]);
}

void World::size_predicted() {
  if (vp_.size() != x_.size()) {
    vp_.resize(x_.size());
    wp_.resize(x_.size());
  }
}

void World::set_displacements(StepContext& ctx, const Displacements& moved) {
  ctx.max_displacement2 = moved.max2;
  ctx.displacement2_sum = moved.sum2;
  ctx.displacement_box2 = moved.box2();
}

void World::stage_integrate_first(StepContext& ctx) {
  const double h = 0.5 * ctx.dt;
  const double dt = ctx.dt;
  const std::size_t n = x_.size();
  size_predicted();
  Displacements moved;
  if (ctx.parallel) {
    // max, min and the finiteness sum do not depend on the order, so the rebuild test does not.
#pragma omp declare reduction(merge : Displacements : omp_out.merge(omp_in)) initializer(omp_priv = Displacements{})
#pragma omp parallel for schedule(static) num_threads(ctx.threads) reduction(merge : moved)
    for (std::size_t p = 0; p < n; ++p) kick_drift(p, h, dt, moved);
  } else {
    for (std::size_t p = 0; p < n; ++p) kick_drift(p, h, dt, moved);
  }
  if (!bodies_.empty()) integrate_bodies_first(ctx, moved);
  set_displacements(ctx, moved);
}

// The second half kick of this step and the first half kick and drift of the next in one pass
// over the particles (no bodies; serial or threaded): the force is the same for both halves, and
// the operations are those of stage_integrate_second then stage_integrate_first, so the bits are too.
void World::stage_kick_kick_drift(const StepContext& ctx, StepContext& next) {
  const double h = 0.5 * ctx.dt;
  const double dt = next.dt;
  const std::size_t n = x_.size();
  size_predicted();
  double sum = 0.0;
  Displacements moved;
  auto body = [&](std::size_t p, Displacements& m) __attribute__((always_inline)) {
    v_[p] += (h * inv_m_[p]) * f_[p];
    w_[p] += (h * inv_i_[p]) * t_[p];
    const double s = v_[p].sum() + w_[p].sum();
    kick_drift(p, h, dt, m);
    return s;
  };
  if (ctx.parallel) {
    // As in stage_integrate_first: the reductions feed only order-free tests (finiteness, bounds).
#pragma omp declare reduction(merge : Displacements : omp_out.merge(omp_in)) initializer(omp_priv = Displacements{})
#pragma omp parallel for schedule(static) num_threads(ctx.threads) reduction(merge : moved) reduction(+ : sum)
    for (std::size_t p = 0; p < n; ++p) sum += body(p, moved);
  } else {
    for (std::size_t p = 0; p < n; ++p) sum += body(p, moved);
  }
  if (!std::isfinite(sum)) throw_velocity_error(ctx);
  set_displacements(next, moved);
}

void World::stage_integrate_second(const StepContext& ctx) {
  const double h = 0.5 * ctx.dt;
  const std::size_t n = x_.size();
  // A running sum of the new velocities is non-finite exactly when one of them is: one add per
  // component instead of a test per particle; the offender is searched for only then.
  double sum = 0.0;
  auto body = [&](std::size_t p) {
    v_[p] += (h * inv_m_[p]) * f_[p];
    w_[p] += (h * inv_i_[p]) * t_[p];
    return v_[p].sum() + w_[p].sum();
  };
  if (ctx.parallel) {
#pragma omp parallel for schedule(static) num_threads(ctx.threads) reduction(+ : sum)
    for (std::size_t p = 0; p < n; ++p) sum += body(p);
  } else {
    for (std::size_t p = 0; p < n; ++p) sum += body(p);
  }
  if (!std::isfinite(sum)) throw_velocity_error(ctx);
  if (!bodies_.empty()) integrate_bodies_second(ctx);
}

void World::throw_velocity_error(const StepContext& ctx) const {
  for (std::size_t p = 0; p < x_.size(); ++p) {
    if (v_[p].allFinite() && w_[p].allFinite()) continue;
    std::ostringstream os;
    os << "step " << ctx.step << ": particle " << p << " has a non-finite velocity or spin";
    throw SimulationError(SimulationError::Kind::NonFinite, ctx.step, static_cast<int>(p), -1, -1, os.str());
  }
  // Every velocity finite but their sum is not: some are near the largest double.
  std::ostringstream os;
  os << "step " << ctx.step << ": velocities beyond the range of double (runaway)";
  throw SimulationError(SimulationError::Kind::NonFinite, ctx.step, -1, -1, -1, os.str());
}

void World::current_velocities_as_predicted() {
  vp_ = v_;
  wp_ = w_;
  // Forces evaluated from scratch see the velocities of now, whoever set them.
  for (auto& f : flags_) f &= static_cast<std::uint8_t>(~(kVelocitySet | kSpinSet));
}

void World::step() { run(1); }

void World::evaluate_forces() {
  dt_fixed_ = true;
  StepContext ctx = make_context();
  current_velocities_as_predicted();
  stage_detect(ctx);
  stage_contact_forces(ctx);
  stage_reduce(ctx);
  if (!bodies_.empty()) stage_reduce_bodies(ctx);
  after_forces(ctx, false);
  max_overlap_step_ = ctx.max_overlap;
  forces_valid_ = true;
}

void World::run(std::int64_t n_steps) {
  dt_fixed_ = true;
  // In pieces that end at the energy checks (world.cpp), where positions and velocities belong to
  // one time; a piece is a run of its own, with the same bits as one long run.
  while (n_steps > 0) {
    const std::int64_t piece = std::min(n_steps, steps_to_energy_check());
    run_piece(piece);
    n_steps -= piece;
    check_energy();
  }
}

void World::run_piece(std::int64_t n_steps) {
  const auto t0 = std::chrono::steady_clock::now();
  // Between two steps of one run nothing outside changes the state, so the second half kick of a
  // step and the first half of the next are one pass (stage_kick_kick_drift); `next` then already
  // holds the next step's displacements.
  const bool fuse = bodies_.empty();
  bool drifted = false;
  StepContext next;
  for (std::int64_t s = 0; s < n_steps; ++s) {
    StepContext ctx = make_context();
    if (drifted) {
      ctx.max_displacement2 = next.max_displacement2;
      ctx.displacement2_sum = next.displacement2_sum;
      ctx.displacement_box2 = next.displacement_box2;
    } else {
      if (!forces_valid_) {
        // Forces at the current time, before the first half kick: the velocities are those of now.
        current_velocities_as_predicted();
        stage_detect(ctx);
        stage_contact_forces(ctx);
        stage_reduce(ctx);
        if (!bodies_.empty()) stage_reduce_bodies(ctx);
        after_forces(ctx, false);
        forces_valid_ = true;
      }
      stage_integrate_first(ctx);
    }
    time_ += dt_;
    ctx.time = time_;
    for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) wall_now_[wi] = wall_state(def_.walls[wi], time_);
    stage_detect(ctx);
    stage_contact_forces(ctx);
    stage_reduce(ctx);
    if (!bodies_.empty()) stage_reduce_bodies(ctx);
    after_forces(ctx, true);
    drifted = fuse && s + 1 < n_steps;
    if (drifted) {
      next.dt = ctx.dt;
      stage_kick_kick_drift(ctx, next);
    } else {
      stage_integrate_second(ctx);
    }
    max_overlap_step_ = ctx.max_overlap;
    if (ctx.max_overlap > max_overlap_peak_) max_overlap_peak_ = ctx.max_overlap;
    ++step_;
    ++stats_.steps;
    stats_.particle_steps += static_cast<double>(n_active());
  }
  stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace admix::dem
