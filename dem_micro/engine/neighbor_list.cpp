// SPDX-License-Identifier: MIT
// Hierarchical-grid Verlet list (Ogarko & Luding 2012) with history carried across rebuilds.
// See neighbor_list.hpp for the ownership rule that makes the merge a linear pass per owner.
#include "dem_micro/engine/neighbor_list.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace admix::dem {
namespace {

constexpr int kDirectMax = 8;                 // levels with at most this many members are scanned directly
constexpr std::int64_t kMaxDim = (1 << 21) - 1;  // cell coordinates are packed in 21 bits each
constexpr std::uint64_t kHashMul = 0x9E3779B97F4A7C15ull;  // Fibonacci hashing (Knuth, TAOCP 3, 6.4)
constexpr int kRadix = 256;                                  // digits of the cell-key sort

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

void NeighborList::build_grid(Grid& g, const NeighborInput& in) {
  g.cell_x.clear();
  g.cell_row.clear();
  g.cell_start.clear();
  g.rows.clear();
  const std::size_t m = g.members.size();
  g.direct = static_cast<int>(m) <= kDirectMax;
  if (g.direct) return;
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
  // Keys as narrow as the box allows (at most 63 bits), ordered by (z, y, x): the fewer the bits,
  // the fewer the radix passes.
  g.x_bits = static_cast<int>(std::bit_width(static_cast<std::uint64_t>(g.dims[0] - 1)));
  g.y_bits = static_cast<int>(std::bit_width(static_cast<std::uint64_t>(g.dims[1] - 1)));
  const int bits = g.x_bits + g.y_bits + static_cast<int>(std::bit_width(static_cast<std::uint64_t>(g.dims[2] - 1)));
  const int z_shift = g.x_bits + g.y_bits;

  for (int b = 0; b < 2; ++b) {
    sort_key_[b].resize(m);
    sort_index_[b].resize(m);
  }
  for (std::size_t a = 0; a < m; ++a) {
    const int p = g.members[a];
    const Vec3 c = (in.position[static_cast<std::size_t>(p)] - g.origin) / h;
    const auto ix = std::min<std::int64_t>(static_cast<std::int64_t>(c.x()), g.dims[0] - 1);
    const auto iy = std::min<std::int64_t>(static_cast<std::int64_t>(c.y()), g.dims[1] - 1);
    const auto iz = std::min<std::int64_t>(static_cast<std::int64_t>(c.z()), g.dims[2] - 1);
    sort_key_[0][a] = static_cast<std::uint64_t>(ix) | (static_cast<std::uint64_t>(iy) << g.x_bits) |
                      (static_cast<std::uint64_t>(iz) << z_shift);
    sort_index_[0][a] = p;
  }
  // Stable LSD radix sort by cell key, 8 bits a pass; members come in ascending index, so they end
  // up sorted by (key, index).
  int src = 0;
  for (int shift = 0; shift < bits; shift += 8) {
    std::array<int, kRadix + 1> count{};
    const std::uint64_t* k_in = sort_key_[src].data();
    const int* i_in = sort_index_[src].data();
    std::uint64_t* k_out = sort_key_[src ^ 1].data();
    int* i_out = sort_index_[src ^ 1].data();
    for (std::size_t a = 0; a < m; ++a) ++count[((k_in[a] >> shift) & (kRadix - 1)) + 1];
    for (int d = 0; d < kRadix; ++d) count[static_cast<std::size_t>(d) + 1] += count[static_cast<std::size_t>(d)];
    for (std::size_t a = 0; a < m; ++a) {
      const std::size_t at = static_cast<std::size_t>(count[(k_in[a] >> shift) & (kRadix - 1)]++);
      k_out[at] = k_in[a];
      i_out[at] = i_in[a];
    }
    src ^= 1;
  }
  const std::vector<std::uint64_t>& key = sort_key_[src];
  std::copy(sort_index_[src].begin(), sort_index_[src].end(), g.members.begin());

  // Cells are runs of equal keys, rows runs of equal key >> x_bits.
  std::size_t n_rows = 0;
  for (std::size_t a = 0; a < m; ++a) {
    if (a == 0 || (key[a] >> g.x_bits) != (key[a - 1] >> g.x_bits)) ++n_rows;
  }
  // Load factor at most 1/4: most lookups, hits and misses alike, end at the first slot.
  const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * n_rows));
  g.rows.assign(capacity, RowSlot{kEmpty, 0, 0});
  g.shift = 64 - std::countr_zero(capacity);
  const std::uint64_t mask = capacity - 1;
  const std::uint64_t x_mask = (std::uint64_t{1} << g.x_bits) - 1;
  RowSlot* open = nullptr;
  for (std::size_t a = 0; a < m; ++a) {
    if (a > 0 && key[a] == key[a - 1]) continue;
    const int cell = static_cast<int>(g.cell_x.size());
    const std::uint64_t row = key[a] >> g.x_bits;
    if (open == nullptr || open->key != row) {
      if (open != nullptr) open->end = cell;
      std::uint64_t slot = (row * kHashMul) >> g.shift;
      while (g.rows[slot].key != kEmpty) slot = (slot + 1) & mask;
      open = &g.rows[slot];
      *open = RowSlot{row, cell, cell};
    }
    g.cell_x.push_back(static_cast<int>(key[a] & x_mask));
    g.cell_row.push_back(row);
    g.cell_start.push_back(static_cast<int>(a));
  }
  open->end = static_cast<int>(g.cell_x.size());
  g.cell_start.push_back(static_cast<int>(m));
}

bool NeighborList::row_range(const Grid& g, std::int64_t cx, std::int64_t iy, std::int64_t iz, int* first, int* last) {
  if (iy < 0 || iz < 0 || iy >= g.dims[1] || iz >= g.dims[2]) return false;
  const std::uint64_t key = static_cast<std::uint64_t>(iy) | (static_cast<std::uint64_t>(iz) << g.y_bits);
  const std::uint64_t mask = g.rows.size() - 1;
  std::uint64_t slot = (key * kHashMul) >> g.shift;
  while (g.rows[slot].key != key) {
    if (g.rows[slot].key == kEmpty) return false;
    slot = (slot + 1) & mask;
  }
  const int* x = g.cell_x.data();
  int b = g.rows[slot].begin;
  const int e = g.rows[slot].end;
  // Cells of a row are in ascending x; rows are short except in sheets of particles.
  if (e - b > 8) {
    b = static_cast<int>(std::lower_bound(x + b, x + e, cx - 1) - x);
  } else {
    while (b < e && x[b] < cx - 1) ++b;
  }
  int c = b;
  while (c < e && x[c] <= cx + 1) ++c;
  *first = g.cell_start[static_cast<std::size_t>(b)];
  *last = g.cell_start[static_cast<std::size_t>(c)];
  return c > b;
}

void NeighborList::build(const NeighborInput& in) {
  const std::size_t n = in.position.size();
  const double skin = in.skin;
  if (grids_.empty() && n > 0) throw std::logic_error("neighbour list: set_levels was not called");

  // 1. Levels and grids of the particles that take part.
  particle_level_.assign(n, -1);
  for (Grid& g : grids_) g.members.clear();
  // Cells reach the watch shell too, so the search finds the watched pairs.
  const double shell = in.shell;
  for (std::size_t l = 0; l < grids_.size(); ++l) grids_[l].h = 2.0 * level_rmax_[l] + skin + shell;
  shell_i.clear();
  shell_j.clear();
  shell_gap.clear();
  const bool bodies = !in.body.empty();
  // The test of pair (i, j) seen from i: listed (returned) or watched (recorded here). Frozen pairs
  // and pairs within one body are neither. The distance test is symmetric bit for bit (r_i + r_j is
  // r_j + r_i, and x_j - x_i only changes sign), so either particle's search makes the same one.
  struct Seen {
    Vec3 x;
    double r;
    bool frozen;
    int body;
  };
  auto seen_from = [&](std::size_t i) {
    return Seen{in.position[i], in.radius[i], (in.flags[i] & kFrozen) != 0, bodies ? in.body[i] : -1};
  };
  auto listed = [&](const Seen& si, int i, int j) __attribute__((always_inline)) {
    const auto ju = static_cast<std::size_t>(j);
    const double rs = si.r + in.radius[ju];
    const double cut = rs + skin;
    const double d2 = (in.position[ju] - si.x).squaredNorm();
    bool pair = !(si.frozen && (in.flags[ju] & kFrozen));
    if (bodies) pair &= si.body < 0 || in.body[ju] != si.body;
    const bool keep = pair && d2 < cut * cut;
    if (pair && !keep && d2 < (cut + shell) * (cut + shell)) {
      shell_i.push_back(i);
      shell_j.push_back(j);
      shell_gap.push_back(std::sqrt(d2) - rs);
    }
    return keep;
  };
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
    hash_slots_ += g.rows.size();
    grid_cells_ += g.cell_x.size();
  }

  // 2. Pairs within a level, found once each from the half stencil of every occupied cell (the
  // cell itself and the 13 neighbours after it in (z, y, x) order), then grouped by owner (the
  // lower index) with a counting sort (`listed` gives the test the owner's own search would make).
  std::size_t n_same = 0;
  auto reserve_pairs = [&](std::size_t more) {
    if (pair_lo_.size() < n_same + more) {
      const std::size_t size = std::max(2 * pair_lo_.size(), n_same + more);
      pair_lo_.resize(size);
      pair_hi_.resize(size);
    }
  };
  // Pairs (i, j), i from [ia, ie), j from [ja, je); `within`: one range, j after i.
  // Room is made per i (at most n more), so that a crowded cell never asks for |cell|^2 slots.
  auto pairs = [&](const int* ia, const int* ie, const int* ja, const int* je, bool within) {
    for (; ia != ie; ++ia) {
      const int* j0 = within ? ia + 1 : ja;
      reserve_pairs(static_cast<std::size_t>(je - j0));
      int* lo = pair_lo_.data();
      int* hi = pair_hi_.data();
      const int i = *ia;
      const Seen si = seen_from(static_cast<std::size_t>(i));
      for (const int* jp = j0; jp != je; ++jp) {
        const int j = *jp;
        const bool keep = listed(si, i, j);
        lo[n_same] = std::min(i, j);
        hi[n_same] = std::max(i, j);
        n_same += keep ? 1 : 0;
      }
    }
  };
  for (const Grid& g : grids_) {
    const int* mem = g.members.data();
    if (g.direct) {
      pairs(mem, mem + g.members.size(), mem, mem + g.members.size(), true);
      continue;
    }
    const std::uint64_t y_mask = (std::uint64_t{1} << g.y_bits) - 1;
    const std::size_t n_cells = g.cell_x.size();
    for (std::size_t c = 0; c < n_cells; ++c) {
      const int* cb = mem + g.cell_start[c];
      const int* ce = mem + g.cell_start[c + 1];
      pairs(cb, ce, cb, ce, true);
      const std::int64_t cx = g.cell_x[c];
      const std::uint64_t row = g.cell_row[c];
      // (x + 1, y, z) is the next cell if it is occupied.
      if (c + 1 < n_cells && g.cell_row[c + 1] == row && g.cell_x[c + 1] == cx + 1) {
        pairs(cb, ce, ce, mem + g.cell_start[c + 2], false);
      }
      const auto cy = static_cast<std::int64_t>(row & y_mask);
      const auto cz = static_cast<std::int64_t>(row >> g.y_bits);
      int first = 0;
      int last = 0;
      if (row_range(g, cx, cy + 1, cz, &first, &last)) pairs(cb, ce, mem + first, mem + last, false);
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        if (row_range(g, cx, cy + dy, cz + 1, &first, &last)) pairs(cb, ce, mem + first, mem + last, false);
      }
    }
  }
  same_offsets_.assign(n + 1, 0);
  for (std::size_t k = 0; k < n_same; ++k) ++same_offsets_[static_cast<std::size_t>(pair_lo_[k]) + 1];
  for (std::size_t p = 0; p < n; ++p) same_offsets_[p + 1] += same_offsets_[p];
  same_partner_.resize(n_same);
  fill_.assign(same_offsets_.begin(), same_offsets_.end() - 1);
  for (std::size_t k = 0; k < n_same; ++k) {
    same_partner_[static_cast<std::size_t>(fill_[static_cast<std::size_t>(pair_lo_[k])]++)] = pair_hi_[k];
  }

  // 3. Candidates per owner (its pairs within its level, then those with every larger level),
  // merged with the old list of that owner.
  old_offsets_.swap(offsets);
  old_partner_.swap(partner);
  old_history_.swap(history);
  owner.clear();
  offsets.assign(n + 1, 0);
  partner.clear();
  history.clear();
  partner.reserve(old_partner_.size() + n);
  history.reserve(old_partner_.size() + n);

  // Every member is looked at at most once per owner, so n slots hold any candidate list; the
  // scan writes each one and advances only past the accepted (no branch on the distance test).
  if (cand_.size() < n + 1) cand_.resize(n + 1);
  int* const cand = cand_.data();
  for (std::size_t p = 0; p < n; ++p) {
    offsets[p] = static_cast<int>(partner.size());
    const int lp = particle_level_[p];
    if (lp < 0) continue;
    const Vec3 xp = in.position[p];
    const bool frozen_p = (in.flags[p] & kFrozen) != 0;
    const Seen sp = seen_from(p);
    const int sb = same_offsets_[p];
    const int se = same_offsets_[p + 1];
    std::copy(same_partner_.begin() + sb, same_partner_.begin() + se, cand);
    std::size_t n_cand = static_cast<std::size_t>(se - sb);
    auto scan = [&](const int* js, const int* je) {
      for (; js != je; ++js) {
        const int j = *js;
        cand[n_cand] = j;
        n_cand += listed(sp, static_cast<int>(p), j) ? 1 : 0;
      }
    };
    for (std::size_t l = static_cast<std::size_t>(lp) + 1; l < grids_.size(); ++l) {
      const Grid& g = grids_[l];
      if (g.members.empty()) continue;
      const int* mem = g.members.data();
      if (g.direct) {
        scan(mem, mem + g.members.size());
        continue;
      }
      const Vec3 c = (xp - g.origin) / g.h;
      const auto cx = static_cast<std::int64_t>(std::floor(c.x()));
      const auto cy = static_cast<std::int64_t>(std::floor(c.y()));
      const auto cz = static_cast<std::int64_t>(std::floor(c.z()));
      // The 27 cells as 9 rows of 3 consecutive cells.
      for (std::int64_t dz = -1; dz <= 1; ++dz) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          int first = 0;
          int last = 0;
          if (row_range(g, cx, cy + dy, cz + dz, &first, &last)) scan(mem + first, mem + last);
        }
      }
    }
    std::sort(cand, cand + n_cand);

    // Merge with the old partners of p: carry history; keep touching pairs not found again.
    std::size_t a = 0;
    int ob = 0;
    int oe = 0;
    if (p + 1 < old_offsets_.size()) {
      ob = old_offsets_[p];
      oe = old_offsets_[p + 1];
    }
    int b = ob;
    while (a < n_cand || b < oe) {
      const int cj = a < n_cand ? cand[a] : std::numeric_limits<int>::max();
      const int oj = b < oe ? old_partner_[static_cast<std::size_t>(b)] : std::numeric_limits<int>::max();
      if (cj == oj) {
        partner.push_back(cj);
        history.push_back(old_history_[static_cast<std::size_t>(b)]);
        ++a;
        ++b;
      } else if (cj < oj) {
        partner.push_back(cj);
        history.push_back(ContactHistory{});
        ++a;
      } else {
        const ContactHistory& h = old_history_[static_cast<std::size_t>(b)];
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
