// SPDX-License-Identifier: MIT
// The pair loop of World's step (stage_contact_forces): every listed pair through the contact law,
// its wrench added to its two particles (serial) or stored and summed per range (threaded).
#include "dem_micro/engine/world.hpp"

#include "dem_micro/contact/contact_kernel_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>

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

// The listed pairs ks[0..W) that go through a stage together, one per lane: pair, owner and
// partner indices and the pair's history.
template <int W>
struct LanePairs {
  std::size_t k[W];
  std::size_t i[W];
  std::size_t j[W];
  ContactHistory* h[W];
  [[gnu::always_inline]] LanePairs(const std::uint32_t* ks, NeighborList& list) {
    for (int l = 0; l < W; ++l) {
      k[l] = ks[l];
      i[l] = static_cast<std::size_t>(list.owner[k[l]]);
      j[l] = static_cast<std::size_t>(list.partner[k[l]]);
      h[l] = &list.history[k[l]];
    }
  }
};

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

// Four lanes where the default target is AVX2 already (a native build), else two.
#if defined(__AVX2__)
using DefaultLanes = Lanes4;
#else
using DefaultLanes = Lanes2;
#endif

template <class Law, class Reduction>
void World::pair_forces(StepContext& ctx, std::size_t range) {
  pair_forces_body<Law, Reduction, DefaultLanes>(ctx, range);
}

#if ADMIX_PAIR_LOOP_AVX2
// Defined before its first use: GCC takes the target attribute of a member template only from a
// declaration that precedes the use (on a definition after it, the loop is compiled for the
// default target, as it was before this order). The threaded loop is one range's call from inside
// the parallel region (World::forces_parallel), not a region of its own: the body of a region is
// outlined into a function of the default target, whatever the target of its caller.
template <class Law, class Reduction>
[[gnu::target("avx2")]] void World::pair_forces_avx2(StepContext& ctx, std::size_t range) {
  pair_forces_body<Law, Reduction, Lanes4>(ctx, range);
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

template <class Law, class Reduction, class Wide>
[[gnu::always_inline]] inline void World::pair_forces_body(StepContext& ctx, [[maybe_unused]] std::size_t range) {
  const std::size_t np = list_.size();
  const std::size_t n = pa_.size();
  const double dt = ctx.dt;
  const double frac = def_.options.max_overlap_fraction;
  // The pairs go in chunks of kChunk in ascending order, each chunk through both stages: stage 1
  // finds its near pairs (within touch distance, or attached) and for them the geometry and the
  // normal law; stage 2 the rest of the law for its active pairs. Stage 1's short bodies keep the
  // divisions of several pairs (the JKR solve) in flight at once; in one loop with the rest of
  // the law they were serialised behind it. Pairs go through stage 1 kWidth<Wide> (four in the
  // AVX2 loop) or two at a time and through stage 2 two at a time, one per lane
  // (contact_kernel_pairs.hpp: the one-pair operations per lane, so the same bits at any width),
  // where that many consecutive pairs of the stage's list share a pair model. Stage 2 at four
  // lanes holds more live values than the sixteen vector registers (a fifth of its samples were
  // stack loads and stores) and was no faster on the 3912 impact, 12 % slower on the 478 one;
  // stage 1 at four lanes keeps twice the square roots and divisions in flight (BENCHMARKS.md).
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
  // How many of the pairs ks[q..end) from q on go through a stage together, one per lane: the
  // widest lane count up to `widest` (four or two) whose pairs are all left and share q's pair
  // model, else one.
  auto group_width = [&](const std::uint32_t* ks, std::size_t q, std::size_t end, std::size_t widest)
                         __attribute__((always_inline)) {
    const int model = pairs_.model[ks[q]];
    std::size_t w = 1;
    while (w < widest && q + w < end && pairs_.model[ks[q + w]] == model) ++w;
    return w == widest ? w : std::min(w, std::size_t{2});
  };
  // Stage 1 of the near pairs ks[0..W) of one pair model, one per lane (V of W lanes).
  auto near_lanes = [&](auto width, const std::uint32_t* ks, std::uint32_t* active, std::size_t& na,
                        std::size_t& bad) __attribute__((always_inline)) {
    using V = typename decltype(width)::type;
    constexpr int W = kWidth<V>;
    const LanePairs<W> lp(ks, list_);
    const std::size_t* k = lp.k;
    double* nk[W];
    for (int l = 0; l < W; ++l) nk[l] = pairs_.n[k[l]].data();
    const PairModel& mod = models_[u(pairs_.model[k[0]])];
    const Real3s<V> d = gather3<V>(pairs_.n.data(), k);
    const V dist = lanes::sqrt(dot(d, d));
    const V inv = 1.0 / dist;
    const V r_i = lanes::from<V>([&](int l) { return pa_.r[lp.i[l]]; });
    const V r_j = lanes::from<V>([&](int l) { return pa_.r[lp.j[l]]; });
    const V delta = (r_i + r_j) - dist;
    scatter3(inv * d, nk);
    V F_ne{};
    const MaskOf<V> act = contact_normal_lanes<Law>(mod.pm, mod.cs, delta, lp.h, F_ne);
    for (int l = 0; l < W; ++l) {
      pairs_.delta[k[l]] = delta[l];
      pairs_.fne[k[l]] = F_ne[l];
    }
    for (int l = 0; l < W; ++l) settle(k[l], act[l] != 0, delta[l], active, na, bad);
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
      const std::size_t w = group_width(near, q, nn, kWidth<Wide>);
      if (w == 1) {
        const std::size_t k0 = near[q];
        const std::size_t i0 = u(list_.owner[k0]);
        const std::size_t j0 = u(list_.partner[k0]);
        const PairModel& mod = models_[u(pairs_.model[k0])];
        const Real3 d = real3(pairs_.n[k0]);
        const double dist = std::sqrt(dot(d, d));
        const double inv = 1.0 / dist;
        const double delta = (pa_.r[i0] + pa_.r[j0]) - dist;
        pairs_.n[k0] = Vec3(d.x * inv, d.y * inv, d.z * inv);
        pairs_.delta[k0] = delta;
        const bool act = contact_normal<Law>(mod.pm, mod.cs, delta, list_.history[k0], pairs_.fne[k0]);
        settle(k0, act, delta, active, na, bad);
      } else if (w == 2) {
        near_lanes(std::type_identity<Lanes2>{}, near + q, active, na, bad);
      } else {
        near_lanes(std::type_identity<Wide>{}, near + q, active, na, bad);
      }
      q += w;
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
                     motion_of(pa_.v[j], pa_.w[j], pa_.vp[j], pa_.wp[j]), pa_.r[i], pa_.r[j], mod.pm, mod.cs, dt, list_.history[k], pw);
    return pw;
  };
  // Stage 2 of the active pairs ks[0..W) of one pair model, one per lane (V of W lanes), each
  // pair's wrench committed in turn (as the pairs come in the list).
  auto finish_lanes = [&](auto width, const std::uint32_t* ks, double& max_delta, std::size_t& bad)
                          __attribute__((always_inline)) {
    using V = typename decltype(width)::type;
    constexpr int W = kWidth<V>;
    const LanePairs<W> lp(ks, list_);
    const std::size_t* k = lp.k;
    const std::size_t* i = lp.i;
    const std::size_t* j = lp.j;
    ContactHistory* const* h = lp.h;
    const PairModel& mod = models_[u(pairs_.model[k[0]])];
    const V delta = lanes::from<V>([&](int l) { return pairs_.delta[k[l]]; });
    const V li = lanes::from<V>([&](int l) { return pa_.r[i[l]]; }) - 0.5 * delta;
    const V lj = lanes::from<V>([&](int l) { return pa_.r[j[l]]; }) - 0.5 * delta;
    // v_rel = (v_j + w_j x r_j) - (v_i + w_i x r_i) with r_i = l_i n, r_j = -l_j n.
    const PairMotions<V> kin{.dv = gather3<V>(pa_.v.data(), j) - gather3<V>(pa_.v.data(), i),
                             .wsum = lj * gather3<V>(pa_.w.data(), j) + li * gather3<V>(pa_.w.data(), i),
                             .w_rel = {}};
    const Real3s<V> wp_i = gather3<V>(pa_.wp.data(), i);
    const Real3s<V> wp_j = gather3<V>(pa_.wp.data(), j);
    const PairMotions<V> damp{.dv = gather3<V>(pa_.vp.data(), j) - gather3<V>(pa_.vp.data(), i),
                              .wsum = lj * wp_j + li * wp_i,
                              .w_rel = wp_i - wp_j};
    const Real3s<V> nv = gather3<V>(pairs_.n.data(), k);
    const double* xi_old[W];
    for (int l = 0; l < W; ++l) xi_old[l] = h[l]->xi.data();
    const PairForcesLanes<V> law = contact_finish_lanes<Law>(
        mod.pm, mod.cs, nv, lanes::from<V>([&](int l) { return pairs_.fne[k[l]]; }),
        lanes::from<V>([&](int l) { return h[l]->a; }), lanes::from<V>([&](int l) { return h[l]->s; }),
        gather3<V>(xi_old), kin, damp, dt);
    double* xi_new[W];
    for (int l = 0; l < W; ++l) xi_new[l] = h[l]->xi.data();
    scatter3(law.xi, xi_new);
    const Real3s<V> nxf = cross(nv, law.force_on_i);
    const Real3s<V> ti = li * nxf + law.rolling_torque_on_i;
    const Real3s<V> tj = lj * nxf - law.rolling_torque_on_i;
    for (int l = 0; l < W; ++l) {
      commit(k[l], PairWrench{.f = lane(law.force_on_i, l), .ti = lane(ti, l), .tj = lane(tj, l), .delta = delta[l]},
             max_delta, bad);
    }
  };
  auto stage2 = [&](const std::uint32_t* active, std::size_t na, double& max_delta, std::size_t& bad)
                    __attribute__((always_inline)) {
    std::size_t q = 0;
    while (q < na) {
      const std::size_t w = group_width(active, q, na, 2);
      if (w == 1) {
        commit(active[q], one(active[q]), max_delta, bad);
      } else {
        finish_lanes(std::type_identity<Lanes2>{}, active + q, max_delta, bad);
      }
      q += w;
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
