// SPDX-License-Identifier: MIT
// Hierarchical-grid Verlet list (Ogarko & Luding 2012) with history carried across rebuilds.
// See neighbor_list.hpp for the ownership rule that makes the merge a linear pass per owner.
#include "dem_micro/engine/neighbor_list.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace admix::dem {
namespace {

constexpr int kDirectMax = 8;                 // levels with at most this many members are scanned directly
constexpr std::int64_t kMaxDim = (1 << 21) - 1;  // cell coordinates are packed in 21 bits each
constexpr std::uint64_t kHashMul = 0x9E3779B97F4A7C15ull;

std::uint64_t pack(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  return static_cast<std::uint64_t>(ix) | (static_cast<std::uint64_t>(iy) << 21) |
         (static_cast<std::uint64_t>(iz) << 42);
}

}  // namespace

void NeighborList::set_levels(std::vector<double> radii, double skin) {
  if (!(skin > 0.0)) throw std::invalid_argument("neighbour list: skin must be > 0");
  std::sort(radii.begin(), radii.end());
  radii.erase(std::unique(radii.begin(), radii.end()), radii.end());
  level_rmin_.clear();
  level_rmax_.clear();
  for (double r : radii) {
    // A level spans a factor 2 in radius, so its 27-cell stencil is never much larger than needed.
    if (level_rmin_.empty() || r > 2.0 * level_rmin_.back()) {
      level_rmin_.push_back(r);
      level_rmax_.push_back(r);
    } else {
      level_rmax_.back() = r;
    }
  }
  grids_.assign(level_rmax_.size(), Grid{});
  for (std::size_t l = 0; l < grids_.size(); ++l) grids_[l].h = 2.0 * level_rmax_[l] + skin;
}

int NeighborList::level_of(double r) const {
  // Levels are few (one per factor 2 in size): a linear scan is fastest.
  for (std::size_t l = 0; l < level_rmax_.size(); ++l) {
    if (r <= level_rmax_[l]) return static_cast<int>(l);
  }
  throw std::invalid_argument("neighbour list: a particle radius is larger than every species radius");
}

void NeighborList::build_grid(Grid& g, const NeighborInput& in) const {
  g.keys.clear();
  g.start.clear();
  g.count.clear();
  g.direct = static_cast<int>(g.members.size()) <= kDirectMax;
  if (g.direct || g.members.empty()) {
    g.direct = true;
    return;
  }
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (int p : g.members) {
    lo = lo.cwiseMin(in.position[static_cast<std::size_t>(p)]);
    hi = hi.cwiseMax(in.position[static_cast<std::size_t>(p)]);
  }
  const Vec3 extent = hi - lo;
  // Coarsen the cells only if the cloud is so wide that 21-bit coordinates would overflow.
  double h = g.h;
  const double need = extent.maxCoeff() / static_cast<double>(kMaxDim - 2);
  if (h < need) h = need;
  g.h = h;
  g.origin = lo;
  for (int a = 0; a < 3; ++a) g.dims[a] = static_cast<std::int64_t>(std::floor(extent[a] / h)) + 1;

  // Sort members by packed cell key, then hash the runs.
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(g.members.size());
  for (int p : g.members) {
    const Vec3 c = (in.position[static_cast<std::size_t>(p)] - g.origin) / h;
    const auto ix = std::min<std::int64_t>(static_cast<std::int64_t>(c.x()), g.dims[0] - 1);
    const auto iy = std::min<std::int64_t>(static_cast<std::int64_t>(c.y()), g.dims[1] - 1);
    const auto iz = std::min<std::int64_t>(static_cast<std::int64_t>(c.z()), g.dims[2] - 1);
    keyed.emplace_back(pack(ix, iy, iz), p);
  }
  std::sort(keyed.begin(), keyed.end());
  std::size_t cells = 0;
  for (std::size_t a = 0; a < keyed.size(); ++a) {
    if (a == 0 || keyed[a].first != keyed[a - 1].first) ++cells;
  }
  const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * cells));
  g.mask = capacity - 1;
  g.keys.assign(capacity, kEmpty);
  g.start.assign(capacity, 0);
  g.count.assign(capacity, 0);
  const int shift = 64 - std::countr_zero(capacity);
  for (std::size_t a = 0; a < keyed.size(); ++a) {
    g.members[a] = keyed[a].second;
    if (a > 0 && keyed[a].first == keyed[a - 1].first) continue;
    std::uint64_t slot = (keyed[a].first * kHashMul) >> shift;
    while (g.keys[slot] != kEmpty) slot = (slot + 1) & g.mask;
    g.keys[slot] = keyed[a].first;
    g.start[slot] = static_cast<int>(a);
    std::size_t b = a;
    while (b < keyed.size() && keyed[b].first == keyed[a].first) ++b;
    g.count[slot] = static_cast<int>(b - a);
  }
}

template <class Visit>
void NeighborList::visit_cell(const Grid& g, std::int64_t ix, std::int64_t iy, std::int64_t iz, Visit&& visit) const {
  if (ix < 0 || iy < 0 || iz < 0 || ix >= g.dims[0] || iy >= g.dims[1] || iz >= g.dims[2]) return;
  const std::uint64_t key = pack(ix, iy, iz);
  const int shift = 64 - std::countr_zero(g.mask + 1);
  std::uint64_t slot = (key * kHashMul) >> shift;
  while (g.keys[slot] != kEmpty) {
    if (g.keys[slot] == key) {
      const int s = g.start[slot];
      const int e = s + g.count[slot];
      for (int a = s; a < e; ++a) visit(g.members[static_cast<std::size_t>(a)]);
      return;
    }
    slot = (slot + 1) & g.mask;
  }
}

void NeighborList::build(const NeighborInput& in) {
  const std::size_t n = in.position.size();
  const double skin = in.skin;
  if (grids_.empty() && n > 0) throw std::logic_error("neighbour list: set_levels was not called");

  // 1. Levels and grids of the particles that take part.
  particle_level_.assign(n, -1);
  for (Grid& g : grids_) {
    g.members.clear();
    g.h = 0.0;
  }
  for (std::size_t l = 0; l < grids_.size(); ++l) grids_[l].h = 2.0 * level_rmax_[l] + skin + in.shell;
  shell_i.clear();
  shell_j.clear();
  shell_gap.clear();
  for (std::size_t p = 0; p < n; ++p) {
    if (in.flags[p] & kRemoved) continue;
    const int l = level_of(in.radius[p]);
    particle_level_[p] = l;
    grids_[static_cast<std::size_t>(l)].members.push_back(static_cast<int>(p));
  }
  grid_cells_ = 0;
  hash_slots_ = 0;
  for (Grid& g : grids_) {
    build_grid(g, in);
    hash_slots_ += g.keys.size();
    for (std::uint64_t k : g.keys) grid_cells_ += (k != kEmpty) ? 1 : 0;
  }

  // 2. Candidates per owner, merged with the old list of that owner.
  std::vector<int> old_offsets;
  std::vector<int> old_partner;
  std::vector<ContactHistory> old_history;
  old_offsets.swap(offsets);
  old_partner.swap(partner);
  old_history.swap(history);
  owner.clear();
  offsets.assign(n + 1, 0);
  partner.reserve(old_partner.size() + n);
  history.reserve(old_partner.size() + n);

  std::vector<int>& cand = scratch_partners_;
  for (std::size_t p = 0; p < n; ++p) {
    offsets[p] = static_cast<int>(partner.size());
    const int lp = particle_level_[p];
    if (lp < 0) continue;
    const Vec3 xp = in.position[p];
    const double rp = in.radius[p];
    const bool frozen_p = (in.flags[p] & kFrozen) != 0;
    const int body_p = in.body.empty() ? -1 : in.body[p];
    cand.clear();
    auto consider = [&](int j, bool same_level) {
      if (same_level && j <= static_cast<int>(p)) return;
      const auto ju = static_cast<std::size_t>(j);
      if (frozen_p && (in.flags[ju] & kFrozen)) return;
      if (body_p >= 0 && in.body[ju] == body_p) return;
      const double rs = rp + in.radius[ju];
      const double cut = rs + skin;
      const double d2 = (in.position[ju] - xp).squaredNorm();
      if (d2 < cut * cut) {
        cand.push_back(j);
      } else if (d2 < (cut + in.shell) * (cut + in.shell)) {
        shell_i.push_back(static_cast<int>(p));
        shell_j.push_back(j);
        shell_gap.push_back(std::sqrt(d2) - rs);
      }
    };
    for (std::size_t l = static_cast<std::size_t>(lp); l < grids_.size(); ++l) {
      const Grid& g = grids_[l];
      const bool same = (l == static_cast<std::size_t>(lp));
      if (g.members.empty()) continue;
      if (g.direct) {
        for (int j : g.members) consider(j, same);
        continue;
      }
      const Vec3 c = (xp - g.origin) / g.h;
      const auto cx = static_cast<std::int64_t>(std::floor(c.x()));
      const auto cy = static_cast<std::int64_t>(std::floor(c.y()));
      const auto cz = static_cast<std::int64_t>(std::floor(c.z()));
      for (std::int64_t dz = -1; dz <= 1; ++dz)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dx = -1; dx <= 1; ++dx)
            visit_cell(g, cx + dx, cy + dy, cz + dz, [&](int j) { consider(j, same); });
    }
    std::sort(cand.begin(), cand.end());

    // Merge with the old partners of p: carry history; keep touching pairs not found again.
    std::size_t a = 0;
    int ob = 0;
    int oe = 0;
    if (p + 1 < old_offsets.size()) {
      ob = old_offsets[p];
      oe = old_offsets[p + 1];
    }
    int b = ob;
    while (a < cand.size() || b < oe) {
      const int cj = a < cand.size() ? cand[a] : std::numeric_limits<int>::max();
      const int oj = b < oe ? old_partner[static_cast<std::size_t>(b)] : std::numeric_limits<int>::max();
      if (cj == oj) {
        partner.push_back(cj);
        history.push_back(old_history[static_cast<std::size_t>(b)]);
        ++a;
        ++b;
      } else if (cj < oj) {
        partner.push_back(cj);
        history.push_back(ContactHistory{});
        ++a;
      } else {
        const ContactHistory& h = old_history[static_cast<std::size_t>(b)];
        const auto oju = static_cast<std::size_t>(oj);
        const bool alive = oju < n && !(in.flags[oju] & kRemoved) && !(frozen_p && (in.flags[oju] & kFrozen));
        if (h.touching && alive) {
          partner.push_back(oj);
          history.push_back(h);
        }
        ++b;
      }
    }
  }
  offsets[n] = static_cast<int>(partner.size());
  owner.resize(partner.size());
  for (std::size_t p = 0; p < n; ++p) {
    for (int k = offsets[p]; k < offsets[p + 1]; ++k) owner[static_cast<std::size_t>(k)] = static_cast<int>(p);
  }
  incidence_offsets.clear();
  incidence.clear();
}

void NeighborList::build_incidence(std::size_t n_particles) {
  incidence_offsets.assign(n_particles + 1, 0);
  for (std::size_t k = 0; k < partner.size(); ++k) {
    ++incidence_offsets[static_cast<std::size_t>(owner[k]) + 1];
    ++incidence_offsets[static_cast<std::size_t>(partner[k]) + 1];
  }
  for (std::size_t p = 0; p < n_particles; ++p) incidence_offsets[p + 1] += incidence_offsets[p];
  incidence.assign(2 * partner.size(), 0);
  std::vector<int> fill(incidence_offsets.begin(), incidence_offsets.end() - 1);
  // Ascending k, so each particle sums its pair forces in the order the serial loop adds them.
  for (std::size_t k = 0; k < partner.size(); ++k) {
    const int kk = static_cast<int>(k);
    incidence[static_cast<std::size_t>(fill[static_cast<std::size_t>(owner[k])]++)] = 2 * kk;
    incidence[static_cast<std::size_t>(fill[static_cast<std::size_t>(partner[k])]++)] = 2 * kk + 1;
  }
}

}  // namespace admix::dem
