// SPDX-License-Identifier: MIT
// The pair loop of World's step (stage_contact_forces): every listed pair through the contact law,
// its wrench added to its two particles (serial) or stored and summed per range (threaded).
#include "dem_micro/engine/world.hpp"

#include "dem_micro/contact/contact_kernel_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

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

using enum PairScratch::State;  // kApart, kInactive, kActive: pairs_.state after the first stage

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

}  // namespace

void World::throw_pair_error(std::size_t k, const StepContext& ctx) const {
  const int i = list_.owner[k];
  const int j = list_.partner[k];
  const double R_star = model_of_pair(k).cs.R_star;
  const double delta = pairs_.delta[k];
  std::ostringstream os;
  os.precision(9);
  os << "step " << ctx.step << ": contact " << k << " between particles " << i << " and " << j;
  if (std::isfinite(delta) && std::isfinite(pairs_.f[k].sum())) {
    os << ": runaway overlap delta = " << delta << " m > " << def_.options.max_overlap_fraction << " R* = "
       << def_.options.max_overlap_fraction * R_star << " m (time step too large or impact too fast)";
    throw SimulationError(SimulationError::Kind::RunawayOverlap, ctx.step, i, j, static_cast<int>(k), os.str());
  }
  os << ": non-finite overlap or force (delta = " << delta << " m)";
  throw SimulationError(SimulationError::Kind::NonFinite, ctx.step, i, j, static_cast<int>(k), os.str());
}

// The two reductions of the pair loop (World::pair_forces). Serial: each pair's force and torque
// are added to its owner's sums and subtracted from its partner's in place, pairs in ascending k,
// so every particle's sum runs in ascending pair order. Threaded: each range evaluates the pairs
// its particles own and adds them in place, in the same order, to the particles of the range that
// are not late (plan_threads); a pair with a late particle stores its wrench, and the late
// particles are summed from the stored wrenches after the region, in ascending pair order (the
// list's incidence table). Both give the same bits.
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
void World::pair_forces(StepContext& ctx, std::size_t range) {
  pair_forces_body<Law, Reduction>(ctx, range);
}

#if ADMIX_PAIR_LOOP_AVX2
// Defined before its first use: GCC takes the target attribute of a member template only from a
// declaration that precedes the use (on a definition after it, the loop is compiled for the
// default target, as it was before this order). The threaded loop is one range's call from inside
// the parallel region (World::forces_parallel), not a region of its own: the body of a region is
// outlined into a function of the default target, whatever the target of its caller.
template <class Law, class Reduction>
[[gnu::target("avx2")]] void World::pair_forces_avx2(StepContext& ctx, std::size_t range) {
  pair_forces_body<Law, Reduction>(ctx, range);
}
#endif

// The pair loop compiled for the one law of the listed pairs, or for AnyLaw where they mix, and
// for AVX2 where the processor has it: the whole list (serial) or range r of plan_ (threaded).
template <class Reduction>
void World::dispatch_pair_loop(StepContext& ctx, std::size_t range) {
  auto run = [&](auto law) {
    using Law = decltype(law);
#if ADMIX_PAIR_LOOP_AVX2
    if (cpu_has_avx2()) {
      pair_forces_avx2<Law, Reduction>(ctx, range);
      return;
    }
#endif
    pair_forces<Law, Reduction>(ctx, range);
  };
  if (pairs_.laws_mixed) {
    run(AnyLaw{});
  } else {
    with_law(pairs_.law, run);
  }
}

void World::stage_contact_forces(StepContext& ctx) {
  pairs_.size_for_loop(list_.size());
  dispatch_pair_loop<SerialSum>(ctx, 0);
}

void World::pair_range(StepContext& ctx, std::size_t range) { dispatch_pair_loop<ThreadedStore>(ctx, range); }

template <class Law, class Reduction>
[[gnu::always_inline]] inline void World::pair_forces_body(StepContext& ctx, [[maybe_unused]] std::size_t range) {
  const std::size_t np = list_.size();
  const std::size_t n = pa_.size();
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
  // state (pairs_.state starts as active after a rebuild or restart, so every pair not active at
  // its first evaluation is cleared once), so the pairs that stay apart cost no store.
  auto clear = [&](std::size_t k) __attribute__((always_inline)) {
    pairs_.f[k].setZero();
    if constexpr (Reduction::threaded) {
      pairs_.ti[k].setZero();
      pairs_.tj[k].setZero();
    }
  };
  // Stage 1 of one pair after its law: its state, and the active list of the chunk. An inactive
  // pair has delta < 0 unless NaN, which stage 2 would have caught, so it is caught here.
  auto settle = [&](std::size_t k, bool act, double delta, std::uint32_t* active, std::size_t& na,
                    std::size_t& bad) __attribute__((always_inline)) {
    if (act) {
      pairs_.state[k] = kActive;
      active[na++] = static_cast<std::uint32_t>(k);
      return;
    }
    if (pairs_.state[k] == kActive) clear(k);
    pairs_.state[k] = kInactive;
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
      const Real3 d = real3(pa_.x[j]) - real3(pa_.x[i]);
      const double rs = pa_.r[i] + pa_.r[j];
      // Apart and not attached: history untouched. NaN fails the test and is evaluated.
      if (dot(d, d) >= rs * rs && !list_.history[k].touching) {
        if (pairs_.state[k] == kActive) clear(k);
        pairs_.state[k] = kApart;
        continue;
      }
      pairs_.n[k] = to_vec3(d);  // the separation, until the normal replaces it
      near[nn++] = static_cast<std::uint32_t>(k);
    }
    std::size_t na = 0;
    std::size_t q = 0;
    while (q < nn) {
      const std::size_t k0 = near[q];
      const std::size_t i0 = u(list_.owner[k0]);
      const std::size_t j0 = u(list_.partner[k0]);
      const PairModel& mod = models_[u(pairs_.model[k0])];
      if (q + 1 < nn && pairs_.model[near[q + 1]] == pairs_.model[k0]) {
        const std::size_t k1 = near[q + 1];
        const std::size_t i1 = u(list_.owner[k1]);
        const std::size_t j1 = u(list_.partner[k1]);
        const Real3x2 d = real3x2(pairs_.n[k0], pairs_.n[k1]);
        const Lanes2 dist = lanes::sqrt(dot(d, d));
        const Lanes2 inv = 1.0 / dist;
        const Lanes2 delta = (Lanes2{pa_.r[i0], pa_.r[i1]} + Lanes2{pa_.r[j0], pa_.r[j1]}) - dist;
        store_lanes(inv * d, pairs_.n[k0], pairs_.n[k1]);
        Lanes2 F_ne{};
        const Mask2 act = contact_normal_x2<Law>(mod.pm, mod.cs, delta, list_.history[k0], list_.history[k1], F_ne);
        pairs_.delta[k0] = delta[0];
        pairs_.delta[k1] = delta[1];
        pairs_.fne[k0] = F_ne[0];
        pairs_.fne[k1] = F_ne[1];
        settle(k0, act[0] != 0, delta[0], active, na, bad);
        settle(k1, act[1] != 0, delta[1], active, na, bad);
        q += 2;
        continue;
      }
      const Real3 d = real3(pairs_.n[k0]);
      const double dist = std::sqrt(dot(d, d));
      const double inv = 1.0 / dist;
      const double delta = (pa_.r[i0] + pa_.r[j0]) - dist;
      pairs_.n[k0] = Vec3(d.x * inv, d.y * inv, d.z * inv);
      pairs_.delta[k0] = delta;
      const bool act = contact_normal<Law>(mod.pm, mod.cs, delta, list_.history[k0], pairs_.fne[k0]);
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
    pairs_.f[k] = to_vec3(pw.f);
    if (!(pw.delta <= frac * models_[u(pairs_.model[k])].cs.R_star) || !wrench_finite(pw)) bad = std::min(bad, k);
    if (pw.delta > max_delta) max_delta = pw.delta;
    if constexpr (Reduction::threaded) {
      // In place for the ends whose particle belongs to this range alone (plan_threads).
      const std::uint8_t mode = plan_.mode[k];
      if (mode & ThreadPlan::kStoreWrench) {
        pairs_.ti[k] = to_vec3(pw.ti);
        pairs_.tj[k] = to_vec3(pw.tj);
      }
      if (mode & ThreadPlan::kSumOwner) {
        const std::size_t i = u(list_.owner[k]);
        add_to(pa_.f[i], pw.f);
        add_to(pa_.t[i], pw.ti);
      }
      if (mode & ThreadPlan::kSumPartner) {
        const std::size_t j = u(list_.partner[k]);
        sub_from(pa_.f[j], pw.f);
        add_to(pa_.t[j], pw.tj);
      }
    } else {
      const std::size_t i = u(list_.owner[k]);
      const std::size_t j = u(list_.partner[k]);
      add_to(pa_.f[i], pw.f);
      add_to(pa_.t[i], pw.ti);
      sub_from(pa_.f[j], pw.f);
      add_to(pa_.t[j], pw.tj);
    }
  };
  auto one = [&](std::size_t k) __attribute__((always_inline)) {
    PairWrench pw;
    pw.delta = pairs_.delta[k];
    const std::size_t i = u(list_.owner[k]);
    const std::size_t j = u(list_.partner[k]);
    const PairModel& mod = models_[u(pairs_.model[k])];
    pair_finish<Law>(real3(pairs_.n[k]), pw.delta, pairs_.fne[k], motion_of(pa_.v[i], pa_.w[i], pa_.vp[i], pa_.wp[i]),
                     motion_of(pa_.v[j], pa_.w[j], pa_.vp[j], pa_.wp[j]), pa_.r[i], pa_.r[j], mod.pm, mod.cs, dt,
                     list_.history[k], pw);
    return pw;
  };
  // Two active pairs k0, k1 of one pair model, one per lane.
  auto two = [&](std::size_t k0, std::size_t k1, PairWrench& p0, PairWrench& p1) __attribute__((always_inline)) {
    const std::size_t i0 = u(list_.owner[k0]);
    const std::size_t i1 = u(list_.owner[k1]);
    const std::size_t j0 = u(list_.partner[k0]);
    const std::size_t j1 = u(list_.partner[k1]);
    const PairModel& mod = models_[u(pairs_.model[k0])];
    ContactHistory& h0 = list_.history[k0];
    ContactHistory& h1 = list_.history[k1];
    const Lanes2 delta{pairs_.delta[k0], pairs_.delta[k1]};
    const Lanes2 li = Lanes2{pa_.r[i0], pa_.r[i1]} - 0.5 * delta;
    const Lanes2 lj = Lanes2{pa_.r[j0], pa_.r[j1]} - 0.5 * delta;
    // v_rel = (v_j + w_j x r_j) - (v_i + w_i x r_i) with r_i = l_i n, r_j = -l_j n.
    const PairMotionx2 kin{.dv = real3x2(pa_.v[j0], pa_.v[j1]) - real3x2(pa_.v[i0], pa_.v[i1]),
                           .wsum = lj * real3x2(pa_.w[j0], pa_.w[j1]) + li * real3x2(pa_.w[i0], pa_.w[i1]),
                           .w_rel = {}};
    const Real3x2 wp_i = real3x2(pa_.wp[i0], pa_.wp[i1]);
    const Real3x2 wp_j = real3x2(pa_.wp[j0], pa_.wp[j1]);
    const PairMotionx2 damp{.dv = real3x2(pa_.vp[j0], pa_.vp[j1]) - real3x2(pa_.vp[i0], pa_.vp[i1]),
                            .wsum = lj * wp_j + li * wp_i,
                            .w_rel = wp_i - wp_j};
    const Real3x2 nv = real3x2(pairs_.n[k0], pairs_.n[k1]);
    const PairForcesx2 law = contact_finish_x2<Law>(
        mod.pm, mod.cs, nv, Lanes2{pairs_.fne[k0], pairs_.fne[k1]}, Lanes2{h0.a, h1.a}, Lanes2{h0.s, h1.s},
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
      if (q + 1 < na && pairs_.model[active[q + 1]] == pairs_.model[k0]) {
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
  if constexpr (!Reduction::threaded) {
    double max_delta = 0.0;
    for (std::size_t p = 0; p < n; ++p) {
      pa_.f[p].setZero();
      pa_.t[p].setZero();
    }
    // The first bad pair is reported at the end of its chunk (the lowest bad pair of the list).
    for (std::size_t kb = 0; kb < np; kb += kChunk) {
      const std::size_t bad = chunk(kb, std::min(np, kb + kChunk), max_delta);
      if (bad < np) throw_pair_error(bad, ctx);
    }
    ctx.max_overlap = max_delta;
  } else {
    // Range `range` of plan_ zeroes its particles' sums and evaluates the pairs they own, in
    // ascending order, in chunks: both stages over a chunk, then the chunk's contact events (a
    // chunk's pairs are still in cache; no pair reads another's). No range writes another's
    // particles. The events, in pair order per range, are joined in range order by
    // forces_parallel: the serial record_pair_events' order. The lowest bad pair and the
    // largest overlap go to the range's scratch.
    const int* off = list_.offsets.data();
    const std::size_t lo = plan_.first[range];
    const std::size_t hi = plan_.first[range + 1];
    ThreadScratch& s = scratch_[range];
    for (std::size_t p = lo; p < hi; ++p) {
      pa_.f[p].setZero();
      pa_.t[p].setZero();
    }
    std::vector<ContactEvent>& ev = s.pair_events;
    ev.clear();
    const bool events = def_.options.contact_events;
    double max_delta = 0.0;
    std::size_t bad = np;
    const auto ke = static_cast<std::size_t>(off[hi]);
    for (auto kb = static_cast<std::size_t>(off[lo]); kb < ke; kb += kChunk) {
      const std::size_t kc = std::min(ke, kb + kChunk);
      bad = std::min(bad, chunk(kb, kc, max_delta));
      if (events) collect_pair_events(kb, kc, ctx, ev);
    }
    s.bad_pair = bad;
    s.max_delta = max_delta;
  }
}

}  // namespace admix::dem
