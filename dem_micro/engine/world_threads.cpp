// SPDX-License-Identifier: MIT
// The threaded part of World's step: the ranges of the threads (plan_threads), the force
// evaluation in one parallel region (forces_parallel) and the reduce (stage_reduce serial,
// reduce_range per range): pair sums of late particles, walls, body forces and events.
//
// Determinism: the serial path adds each pair's force to its two particles in ascending pair
// order. The parallel path splits the particles into ranges, each evaluating the pairs its
// particles own in ascending order: a particle whose pairs all belong to its own range gets the
// same sum in place; one with a pair in another range is summed after the pair loop from the
// stored wrenches, in that same order (the list's incidence table). Both give the same bits for
// any thread count.
#include "dem_micro/engine/world.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <utility>

#include <omp.h>

namespace admix::dem {

// The ranges of the threaded step, one per thread, cut where the estimated work of the pair loop,
// the reduce and the kicks is shared evenly. The weights are instruction counts of this code
// (callgrind, Couette mixer and anchor impact): per particle about 160 for the kicks and the
// reduce and 95 per wall; per owned pair 40 for the first stage of the law, and 430 more where the
// pair touches or overlaps now (the rest of the law; contacts change slowly between rebuilds).
// The split changes no bits: a particle touched by a pair of another range (a "late" one) is
// summed from stored wrenches in ascending pair order, every other one in place by its own range,
// also in ascending pair order.
void World::plan_threads(const StepContext& ctx) {
  const std::size_t n = pa_.size();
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
      const double rs = pa_.r[p] + pa_.r[j];
      if (hist[k].touching || (pa_.x[j] - pa_.x[p]).squaredNorm() < rs * rs) c += kTouchCost;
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
  plan_.late_ids.clear();
  plan_.late_first.assign(R + 1, 0);
  for (std::size_t q = 0; q < R; ++q) {
    for (std::size_t p = plan_.first[q]; p < plan_.first[q + 1]; ++p) {
      if (plan_.late[p]) plan_.late_ids.push_back(p);
    }
    plan_.late_first[q + 1] = plan_.late_ids.size();
  }
  plan_.mode.resize(np);
  for (std::size_t k = 0; k < np; ++k) {
    const std::uint8_t li = plan_.late[u(list_.owner[k])];
    const std::uint8_t lj = plan_.late[u(partner[k])];
    using P = ThreadPlan;
    plan_.mode[k] =
        static_cast<std::uint8_t>((li ? 0 : P::kSumOwner) | (lj ? 0 : P::kSumPartner) | (li | lj ? P::kStoreWrench : 0));
  }
  plan_.n_particles = n;
  plan_.n_pairs = np;
  plan_.stale = false;
}

void World::stage_reduce(StepContext& ctx) {
  const std::size_t n = pa_.size();
  const bool walls = !def_.walls.empty();
  const bool ext = !pa_.f_ext.empty();
  const bool grav = def_.options.gravity.has_value();
  double max_delta = ctx.max_overlap;
  const Vec3 g = grav ? *def_.options.gravity : Vec3::Zero();
  if (walls || ext || grav) {
    for (std::size_t p = 0; p < n; ++p) {
      if (walls) wall_forces(p, ctx, max_delta);
      if (ext) pa_.f[p] += pa_.f_ext[p];
      if (grav && pa_.live(p)) pa_.f[p] += pa_.m[p] * g;
    }
  }
  ctx.max_overlap = max_delta;
}

namespace {
// Two lists in ascending particle order (`key` of an element) as one, in that order.
template <class T, class Key, class F>
void merged(const std::vector<T>& a, const std::vector<T>& b, Key key, F&& f) {
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && key(a[i]) < key(b[j]))) {
      f(a[i++]);
    } else {
      f(b[j++]);
    }
  }
}
}  // namespace

// One parallel region per force evaluation. Each range (plan_) runs its pair loop, then the reduce
// of its particles that are not late (their pair sums are complete: every pair touching them is
// the range's own), and kicks them; no other range reads or writes those particles, so nothing
// waits for the other threads until the region's end. After it, on one thread, the few late
// particles (touched by pairs of other ranges) are summed from the stored wrenches, get their
// walls and body forces, and are kicked. The events and the powered particles of the two passes
// are merged in particle order, so that joined in range order they are those of the serial pass
// (pairs in list order, which is owner order, then walls by particle); the errors are those the
// serial step throws first: the lowest bad pair, else the wall error of the lowest particle, else
// the velocity check of the kicks. (On an error the run stops; the kicks some particles had by
// then are not undone.)
void World::forces_parallel(StepContext& ctx, Kicks kicks, bool advance, StepContext* next) {
  pairs_.size_for_loop(list_.size());
  plan_threads(ctx);
  if (def_.options.contact_events) size_wall_touch_prev();
  if (kicks != Kicks::None) size_predicted();
  const std::size_t R = plan_.ranges();
  if (scratch_.size() < R) scratch_.resize(R);
  scratch_used_ = R;
  const double dt_next = next ? next->dt : ctx.dt;
  Displacements moved;
  double sum = 0.0;
#pragma omp declare reduction(merge : Displacements : omp_out.merge(omp_in)) initializer(omp_priv = Displacements{})
#pragma omp parallel num_threads(ctx.threads) reduction(merge : moved) reduction(+ : sum)
  {
    const auto T = static_cast<std::size_t>(omp_get_num_threads());
    for (auto r = static_cast<std::size_t>(omp_get_thread_num()); r < R; r += T) {
      ThreadScratch& s = scratch_[r];
      s.error = nullptr;
      pair_range(ctx, r);
      reduce_range(nullptr, plan_.first[r], plan_.first[r + 1], ctx, s, s.walls);
      if (kicks != Kicks::None) {
        const std::size_t hi = s.error ? s.error_at : plan_.first[r + 1];
        sum += kick_particles(nullptr, plan_.first[r], hi, kicks, ctx, dt_next, moved);
      }
    }
  }
  std::size_t bad = list_.size();
  for (std::size_t r = 0; r < R; ++r) bad = std::min(bad, scratch_[r].bad_pair);
  if (bad < list_.size()) throw_pair_error(bad, ctx);
  // The late particles, ascending; a range that stopped at an error needs only those below it.
  const std::size_t* late = plan_.late_ids.data();
  ThreadScratch* first_error = nullptr;
  double max_delta = 0.0;
  for (std::size_t r = 0; r < R; ++r) {
    ThreadScratch& s = scratch_[r];
    std::size_t b = plan_.late_first[r + 1];
    if (s.error) b = static_cast<std::size_t>(std::lower_bound(late + plan_.late_first[r], late + b, s.error_at) - late);
    reduce_range(late, plan_.late_first[r], b, ctx, s, s.late_walls);
    if (s.error && (!first_error || s.error_at < first_error->error_at)) first_error = &s;
    max_delta = std::max(max_delta, s.max_delta);
  }
  if (first_error) std::rethrow_exception(std::exchange(first_error->error, nullptr));
  ctx.max_overlap = max_delta;
  const std::size_t nw = def_.walls.size();
  if (def_.options.contact_events) {
    for (std::size_t r = 0; r < R; ++r)
      events_.insert(events_.end(), scratch_[r].pair_events.begin(), scratch_[r].pair_events.end());
    for (std::size_t wi = 0; wi < nw; ++wi) {
      for (std::size_t r = 0; r < R; ++r) {
        merged(scratch_[r].walls.events[wi], scratch_[r].late_walls.events[wi], [](const ContactEvent& e) { return e.i; },
               [&](const ContactEvent& e) { events_.push_back(e); });
      }
    }
  }
  if (moving_walls_ && advance) add_wall_work_parallel(ctx);
  if (kicks == Kicks::None) return;
  sum += kick_particles(late, 0, plan_.late_ids.size(), kicks, ctx, dt_next, moved);
  if (!std::isfinite(sum)) throw_velocity_error(ctx);
  if (kicks == Kicks::SecondFirstDrift) set_displacements(*next, moved);
}

void World::reduce_range(const std::size_t* ids, std::size_t lo, std::size_t hi, StepContext& ctx, ThreadScratch& s,
                         ThreadScratch::Walls& out) {
  const std::size_t nw = def_.walls.size();
  out.events.resize(nw);
  out.powered.resize(nw);
  for (std::size_t wi = 0; wi < nw; ++wi) {
    out.events[wi].clear();
    out.powered[wi].clear();
  }
  if (lo >= hi) return;
  const bool ext = !pa_.f_ext.empty();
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
  const std::uint8_t* late = plan_.late.data();
  const bool all_walls = nw > kReachWalls;
  double max_delta = s.max_delta;
  // One particle; false after an error (recorded in s), which ends the pass.
  auto one = [&](std::size_t p) __attribute__((always_inline)) {
    if (late[p]) {
      // Its pairs in ascending order, as the serial loop adds them.
      Vec3 f = Vec3::Zero();
      Vec3 t = Vec3::Zero();
      for (int e = off[p]; e < off[p + 1]; ++e) {
        const int entry = inc[e];
        const auto k = static_cast<std::size_t>(entry >> 1);
        if (entry & 1) {
          f -= pairs_.f[k];
          t += pairs_.tj[k];
        } else {
          f += pairs_.f[k];
          t += pairs_.ti[k];
        }
      }
      pa_.f[p] = f;
      pa_.t[p] = t;
    }
    // The walls within the particle's reach (make_wall_reach): outside it nothing changes, and
    // its power is +0 (record_wall_events_and_work), so only these are visited.
    const std::uint32_t reach = nw == 0 ? 0 : all_walls ? ~std::uint32_t{0} : wall_reach_[p] | wall_reach_all_;
    if (reach != 0) {
      try {
        wall_forces(p, ctx, max_delta);
      } catch (...) {
        s.error = std::current_exception();
        s.error_at = p;
        return false;
      }
    }
    const bool live = pa_.live(p);
    if (ext) pa_.f[p] += pa_.f_ext[p];
    if (grav && live) pa_.f[p] += pa_.m[p] * g;
    if (reach == 0) return true;
    for (std::size_t wi = 0; wi < nw; ++wi) {
      if (!all_walls && !((reach >> wi) & 1u)) continue;
      const WallView& wv = view[wi];
      // The work of the moving walls sums only nonzero powers (add_wall_work_parallel).
      if (wv.power && live && wv.power[p] != 0.0) out.powered[wi].push_back(static_cast<int>(p));
      if (!events) continue;
      // As record_wall_events_and_work, for particle p.
      const std::uint8_t tc = wv.hist[p].touching ? 1 : 0;
      if (tc == wv.prev[p]) continue;
      wv.prev[p] = tc;
      if (!track[p]) continue;
      out.events[wi].push_back(wall_event(p, wi, ctx.step, tc != 0));
    }
    return true;
  };
  if (ids) {
    for (std::size_t q = lo; q < hi; ++q) {
      if (!one(ids[q])) break;
    }
  } else {
    for (std::size_t p = lo; p < hi; ++p) {
      if (!late[p] && !one(p)) break;
    }
  }
  s.max_delta = max_delta;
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
      merged(scratch_[t].walls.powered[wi], scratch_[t].late_walls.powered[wi], [](int p) { return p; },
             [&](int p) { power += pw[u(p)]; });
    }
    wall_work_[wi] += power * ctx.dt;
  }
}

}  // namespace admix::dem
