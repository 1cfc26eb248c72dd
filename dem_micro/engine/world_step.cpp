// SPDX-License-Identifier: MIT
// The step of World as named stages (detect -> contact forces -> reduce -> integrate) that share
// one StepContext. Velocity Verlet: v(t+dt/2) = v(t) + dt/2 F(t)/m,
// x(t+dt) = x(t) + dt v(t+dt/2), forces at t+dt, v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m; the same
// for omega with I = 2/5 m R^2. The forces at t+dt need v(t+dt), which is not known yet: the
// tangential spring advances with the drift's own velocity v(t+dt/2) (xi += v_t dt is then the
// tangential displacement of the step), while the dashpots and the rolling direction see the
// prediction v(t+dt/2) + dt/2 F(t)/m, written by the first half kick (pa_.vp, pa_.wp). Seeing
// v(t+dt/2) instead made the dashpot act half a step late, which at 0.2 dt_R took 5-11 % off
// e = 0.1 (BENCHMARKS.md, time step section). Sub-spheres of bodies see their body's predicted
// motion (v + dt/2 F/M, L + dt/2 tau). A velocity set from outside between two steps (a driver
// that prescribes the motion) is taken as the velocity of the step: its dashpots see v(t+dt/2).
// The pair loop is in world_pair_loop.cpp, the wall contacts and contact events in
// world_walls.cpp, the threaded reduce in world_threads.cpp.
#include "dem_micro/engine/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

#include <omp.h>

namespace admix::dem {

StepContext World::make_context() const {
  StepContext ctx;
  ctx.dt = dt_;
  ctx.time = time_;
  ctx.step = step_;
  ctx.parallel = uses_parallel_path();
  ctx.threads = threads_;
  return ctx;
}

// The contact model of a pair is fixed between rebuilds (species and frozen flags change only
// through calls that force a rebuild); the pair loop is compiled for the one law of the listed
// pairs, else for AnyLaw.
void World::assign_pair_models() {
  const std::size_t np = list_.size();
  pairs_.model.resize(np);
  for (std::size_t k = 0; k < np; ++k) {
    pairs_.model[k] = static_cast<int>(model_index(u(list_.owner[k]), u(list_.partner[k])));
  }
  pairs_.laws_mixed = false;
  pairs_.law = np > 0 ? models_[u(pairs_.model[0])].cs.law.kind : ContactLawKind::Jkr;
  for (std::size_t k = 1; k < np && !pairs_.laws_mixed; ++k)
    pairs_.laws_mixed = models_[u(pairs_.model[k])].cs.law.kind != pairs_.law;
}

void World::rebuild(StepContext& ctx) {
  const auto body_of = book_.bodies.empty() ? std::span<const int>{} : std::span<const int>(book_.body_of);
  list_.build(NeighborInput{pa_.x, pa_.r, pa_.flags, skin_, body_of, shell_});
  if (ctx.parallel) list_.build_incidence(pa_.size());
  pa_.x_build = pa_.x;
  const std::size_t np = list_.size();
  assign_pair_models();
  pairs_.f.assign(np, Vec3::Zero());
  pairs_.delta.assign(np, 0.0);
  pairs_.state.clear();  // the pairs of the new list have not been evaluated
  if (def_.options.contact_events) pairs_.take_touching(list_.history);
  if (ctx.parallel) pairs_.zero_torques(np);
  if (!def_.walls.empty()) make_wall_reach(pa_.x_build);
  list_dirty_ = false;
  ++stats_.rebuilds;
}

void World::stage_detect(StepContext& ctx) {
  const double half_skin2 = 0.25 * skin_ * skin_;
  const std::size_t n = pa_.size();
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
      if (pa_.x[p].allFinite()) continue;
      std::ostringstream os;
      os << "step " << ctx.step << ": particle " << p << " has a non-finite position or velocity";
      throw SimulationError(SimulationError::Kind::NonFinite, ctx.step, static_cast<int>(p), -1, -1, os.str());
    }
  }
  if (def_.options.domain) {
    const Domain& dom = *def_.options.domain;
    for (std::size_t p = 0; p < n; ++p) {
      if (pa_.flags[p] & kRemoved) continue;
      if ((pa_.x[p].array() >= dom.lo.array()).all() && (pa_.x[p].array() <= dom.hi.array()).all()) continue;
      if (dom.policy == Domain::Policy::Throw) {
        std::ostringstream os;
        os.precision(9);
        os << "step " << ctx.step << ": particle " << p;
        if (pa_.flags[p] & kMember) os << " (a sub-sphere of body " << book_.body_of[p] << ")";
        os << " left the domain at (" << pa_.x[p].x() << ", " << pa_.x[p].y() << ", " << pa_.x[p].z() << ") m";
        throw SimulationError(SimulationError::Kind::LeftDomain, ctx.step, static_cast<int>(p), -1, -1, os.str());
      }
      if (pa_.flags[p] & kMember) {  // a body leaves as a whole
        remove_body(u(book_.body_of[p]), ctx);
        need = true;
        continue;
      }
      removed_.push_back(RemovedParticle{static_cast<int>(p), ctx.step, pa_.x[p]});
      pa_.pin(p, kRemoved);
      for (std::size_t wi = 0; wi < wall_hist_.size(); ++wi) wall_hist_[wi][p] = ContactHistory{};
      need = true;
    }
  }
  if (need) {
    rebuild(ctx);
    plan_.stale = true;
  } else if (!def_.walls.empty()) {
    check_wall_reach(ctx);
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
    const Vec3 dd = (pa_.x[i] - pa_.x_build[i]) - (pa_.x[j] - pa_.x_build[j]);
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

// The particle arrays of the kicks and the drift as plain pointers. Held in locals, they let the
// compiler keep them, the step's constants and the displacement sums in registers across the
// stores of a particle (a byte store to the flags may alias any object, so through the vectors
// every pointer was loaded again after it, several times per particle).
struct KickArrays {
  Vec3* x;
  Vec3* v;
  Vec3* w;
  Vec3* vp;
  Vec3* wp;
  const Vec3* f;
  const Vec3* t;
  const Vec3* x_build;
  const double* inv_m;
  const double* inv_i;
  std::uint8_t* flags;
};

namespace {

// The first half kick and the drift of particle p (sub-spheres move with their bodies).
[[gnu::always_inline]] inline void kick_drift_of(const KickArrays& a, std::size_t p, double h, double dt,
                                                 Displacements& moved) {
  constexpr auto kSet = static_cast<std::uint8_t>(kVelocitySet | kSpinSet);
  if (a.flags[p] & kMember) return;  // moved with its body
  const Vec3 dv = (h * a.inv_m[p]) * a.f[p];
  const Vec3 dw = (h * a.inv_i[p]) * a.t[p];
  // A velocity set from outside since the last step (a driver prescribing the motion, as the
  // quasi-static collide does each step) is the velocity of the whole step.
  const std::uint8_t set = a.flags[p] & kSet;
  if (set) a.flags[p] &= static_cast<std::uint8_t>(~kSet);
  a.v[p] += dv;
  a.w[p] += dw;
  // Predicted v(t+dt) = v(t+dt/2) + dt/2 F(t)/m for the dashpots (file comment); for a
  // prescribed velocity the dashpots see the drift's v(t+dt/2).
  a.vp[p] = (set & kVelocitySet) ? a.v[p] : Vec3(a.v[p] + dv);
  a.wp[p] = (set & kSpinSet) ? a.w[p] : Vec3(a.w[p] + dw);
  a.x[p] += dt * a.v[p];
  moved.add(a.x[p] - a.x_build[p]);
}

// The second half kick of a step, then kick_drift_of for the next; returns the sum of the new
// v and w components (non-finite exactly when one of them is).
[[gnu::always_inline]] inline double kick_kick_drift_of(const KickArrays& a, std::size_t p, double h, double dt,
                                                        Displacements& moved) {
  a.v[p] += (h * a.inv_m[p]) * a.f[p];
  a.w[p] += (h * a.inv_i[p]) * a.t[p];
  const double s = a.v[p].sum() + a.w[p].sum();
  kick_drift_of(a, p, h, dt, moved);
  return s;
}

}  // namespace

KickArrays World::kick_arrays() {
  return KickArrays{pa_.x.data(),       pa_.v.data(),     pa_.w.data(),     pa_.vp.data(),
                    pa_.wp.data(),      pa_.f.data(),     pa_.t.data(),     pa_.x_build.data(),
                    pa_.inv_m.data(),   pa_.inv_i.data(), pa_.flags.data()};
}

[[gnu::always_inline]] inline void World::kick_drift(std::size_t p, double h, double dt, Displacements& moved) {
  kick_drift_of(kick_arrays(), p, h, dt, moved);
}

void World::size_predicted() {
  if (pa_.vp.size() != pa_.size()) {
    pa_.vp.resize(pa_.size());
    pa_.wp.resize(pa_.size());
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
  const std::size_t n = pa_.size();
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
  if (!book_.bodies.empty()) integrate_bodies_first(ctx, moved);
  set_displacements(ctx, moved);
}

// The second half kick of this step and the first half kick and drift of the next in one pass
// over the particles (no bodies; serial; forces_parallel does it per range): the force is the same for both halves, and
// the operations are those of stage_integrate_second then stage_integrate_first, so the bits are too.
void World::stage_kick_kick_drift(const StepContext& ctx, StepContext& next) {
  const double h = 0.5 * ctx.dt;
  const double dt = next.dt;
  const std::size_t n = pa_.size();
  size_predicted();
  double sum = 0.0;
  Displacements moved;
  // Copies that nothing else sees, so that they stay in registers; the same operations in the
  // same order as stage_integrate_second then stage_integrate_first.
  const KickArrays a = kick_arrays();
  const double hb = h;
  const double dtb = dt;
  Displacements mb;
  double sb = 0.0;
  for (std::size_t p = 0; p < n; ++p) sb += kick_kick_drift_of(a, p, hb, dtb, mb);
  moved = mb;
  sum = sb;
  if (!std::isfinite(sum)) throw_velocity_error(ctx);
  set_displacements(next, moved);
}

// The kicks of the threaded step (forces_parallel), per particle the operations of
// stage_integrate_second, or of stage_kick_kick_drift, so the bits are theirs: the particles of
// [lo, hi) that are not late (ids null) or the late ones ids[lo..hi). The velocity sum and the
// displacements feed only order-free tests (finiteness, bounds), as in stage_integrate_first.
double World::kick_particles(const std::size_t* ids, std::size_t lo, std::size_t hi, Kicks kicks, const StepContext& ctx,
                             double dt_next, Displacements& moved) {
  // Locals, kept in registers (`moved` is the region's per-thread reduction variable), as in
  // stage_kick_kick_drift.
  const KickArrays a = kick_arrays();
  const double h = 0.5 * ctx.dt;
  const double dt = dt_next;
  const std::uint8_t* late = plan_.late.data();
  Displacements m = moved;
  auto pass = [&](auto drift) __attribute__((always_inline)) {
    double sum = 0.0;
    auto one = [&](std::size_t p) __attribute__((always_inline)) {
      if constexpr (decltype(drift)::value) {
        sum += kick_kick_drift_of(a, p, h, dt, m);
      } else {
        a.v[p] += (h * a.inv_m[p]) * a.f[p];
        a.w[p] += (h * a.inv_i[p]) * a.t[p];
        sum += a.v[p].sum() + a.w[p].sum();
      }
    };
    if (ids) {
      for (std::size_t q = lo; q < hi; ++q) one(ids[q]);
    } else {
      for (std::size_t p = lo; p < hi; ++p) {
        if (!late[p]) one(p);
      }
    }
    return sum;
  };
  const double sum = kicks == Kicks::SecondFirstDrift ? pass(std::true_type{}) : pass(std::false_type{});
  moved = m;
  return sum;
}

void World::stage_integrate_second(const StepContext& ctx) {
  const double h = 0.5 * ctx.dt;
  const std::size_t n = pa_.size();
  // A running sum of the new velocities is non-finite exactly when one of them is: one add per
  // component instead of a test per particle; the offender is searched for only then.
  double sum = 0.0;
  auto body = [&](std::size_t p) {
    pa_.v[p] += (h * pa_.inv_m[p]) * pa_.f[p];
    pa_.w[p] += (h * pa_.inv_i[p]) * pa_.t[p];
    return pa_.v[p].sum() + pa_.w[p].sum();
  };
  if (ctx.parallel) {
#pragma omp parallel for schedule(static) num_threads(ctx.threads) reduction(+ : sum)
    for (std::size_t p = 0; p < n; ++p) sum += body(p);
  } else {
    for (std::size_t p = 0; p < n; ++p) sum += body(p);
  }
  if (!std::isfinite(sum)) throw_velocity_error(ctx);
  if (!book_.bodies.empty()) integrate_bodies_second(ctx);
}

void World::throw_velocity_error(const StepContext& ctx) const {
  for (std::size_t p = 0; p < pa_.size(); ++p) {
    if (pa_.v[p].allFinite() && pa_.w[p].allFinite()) continue;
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
  pa_.vp = pa_.v;
  pa_.wp = pa_.w;
  // Forces evaluated from scratch see the velocities of now, whoever set them.
  for (auto& f : pa_.flags) f &= static_cast<std::uint8_t>(~(kVelocitySet | kSpinSet));
}

void World::step() { run(1); }

// Contact forces, reduce, body sums, events and wall work of one evaluation (no kicks).
void World::stage_forces(StepContext& ctx, bool advance) {
  if (ctx.parallel) {
    forces_parallel(ctx, Kicks::None, advance, nullptr);
  } else {
    stage_contact_forces(ctx);
    stage_reduce(ctx);
  }
  if (!book_.bodies.empty()) stage_reduce_bodies(ctx);
  after_forces(ctx, advance);
}

void World::evaluate_forces() {
  dt_fixed_ = true;
  StepContext ctx = make_context();
  current_velocities_as_predicted();
  stage_detect(ctx);
  stage_forces(ctx, false);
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
  const bool fuse = book_.bodies.empty();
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
        stage_forces(ctx, false);
        forces_valid_ = true;
      }
      stage_integrate_first(ctx);
    }
    time_ += dt_;
    ctx.time = time_;
    for (std::size_t wi = 0; wi < def_.walls.size(); ++wi) wall_now_[wi] = wall_state(def_.walls[wi], time_);
    stage_detect(ctx);
    drifted = fuse && s + 1 < n_steps;
    next.dt = ctx.dt;
    if (ctx.parallel && fuse) {
      // Forces and kicks in one parallel region (world_threads.cpp).
      forces_parallel(ctx, drifted ? Kicks::SecondFirstDrift : Kicks::Second, true, &next);
    } else {
      stage_forces(ctx, true);
      if (drifted) {
        stage_kick_kick_drift(ctx, next);
      } else {
        stage_integrate_second(ctx);
      }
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
