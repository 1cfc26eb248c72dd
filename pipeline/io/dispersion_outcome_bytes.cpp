// SPDX-License-Identifier: MIT
// Byte layout of a carrier's dispersion result (dispersion_outcome_bytes.hpp): every field in
// declaration order, native sizes and byte order. One visitor serves both directions, so the
// writer and the reader cannot drift apart.
#include "pipeline/io/dispersion_outcome_bytes.hpp"

#include "dem_micro/engine/byte_archive.hpp"

#include <stdexcept>

namespace admix::pipeline::io {
namespace {

constexpr std::uint32_t kLayout = 1;

template <class A, class F>
void visit_force(A& a, F& f) {
  a(f.values), a(f.median), a(f.geometric_mean), a(f.geometric_sd), a(f.min), a(f.max), a(f.bin_edges), a(f.counts);
}

template <class A, class M>
void visit_metrics(A& a, M& m) {
  a(m.n_attached), a(m.n_detached), a(m.carrier_drug_contacts), a(m.drug_drug_contacts), a(m.contact_points),
      a(m.drug_histogram), a(m.force_histogram), a(m.layers), a(m.coated);
  visit_force(a, m.contact_force);
  visit_force(a, m.drug_force);
  a(m.contact_r_star), a(m.contact_gamma), a(m.contact_site);
}

template <class A, class L>
void visit_log(A& a, L& l) {
  a(l.median), a(l.geometric_sd), a(l.mean_log), a(l.var_log);
}

template <class A, class S>
void visit_state(A& a, S& s) {
  a(s.step), a(s.time), a(s.position), a(s.velocity), a(s.carrier_position), a(s.carrier_orientation);
}

template <class A, class R>
void visit_run(A& a, R& r) {
  a(r.speed_m_s), a(r.impact_energy_J), a(r.dispersion_ratio), a(r.energy_ratio), a(r.n_crushed), a(r.rebounded),
      a(r.settled), a(r.carrier_rebound_velocity_m_s), a(r.momentum_before), a(r.carrier_omega_after), a(r.wall_s),
      a(r.max_overlap_m), a(r.steps);
  visit_metrics(a, r.after);
  visit_state(a, r.state_before);
  visit_state(a, r.state_after);
}

template <class A, class U>
void visit_unit(A& a, U& u) {
  a(u.drug_positions), a(u.steps), a(u.kinetic_energy_J), a(u.ke_limit_J);
  visit_metrics(a, u.metrics);
  a(u.adhesion.total_J), a(u.adhesion.carrier_drug_J), a(u.adhesion.drug_drug_J);
  a(u.carrier_mass_kg), a(u.drug_mass_kg), a(u.bounding_radius_m), a(u.build_wall_s);
}

template <class A, class C>
void visit_site(A& a, C& c) {
  a(c.input_median), a(c.input_geometric_sd);
  visit_log(a, c.sites);
  visit_log(a, c.contacted);
  visit_log(a, c.r_star);
  a(c.distinct_sites), a(c.predicted_median_N), a(c.predicted_geometric_sd), a(c.measured_median_N),
      a(c.measured_geometric_sd);
}

}  // namespace

// GCC 12 at -O3 reports a false -Wstringop-overflow in std::vector<unsigned char>::insert as the
// archive grows from empty (the sizes it reasons about are the empty vector's).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overflow"
std::vector<std::uint8_t> encode_dispersion_result(const dem::DispersionResult& r) {
  dem::ByteWriter w;
  auto put = [&w](const auto& v) { w.put(v); };
  w.put(kLayout);
  visit_unit(put, r.unit);
  w.put(static_cast<std::uint8_t>(r.unit.site_energy ? 1 : 0));
  if (r.unit.site_energy) visit_site(put, *r.unit.site_energy);
  w.put(static_cast<std::uint64_t>(r.runs.size()));
  for (const auto& run : r.runs) visit_run(put, run);
  w.put(r.dt);
  w.put(r.wall_z_m);
  return w.take();
}
#pragma GCC diagnostic pop

dem::DispersionResult decode_dispersion_result(std::span<const std::uint8_t> bytes) {
  dem::ByteReader rd(bytes);
  if (rd.get<std::uint32_t>() != kLayout)
    throw std::invalid_argument("dispersion result of another layout (written by another admix version)");
  auto get = [&rd](auto& v) { rd.get(v); };
  dem::DispersionResult r;
  visit_unit(get, r.unit);
  if (rd.get<std::uint8_t>() != 0) {
    r.unit.site_energy.emplace();
    visit_site(get, *r.unit.site_energy);
  }
  const auto n = rd.get<std::uint64_t>();
  if (n > bytes.size()) throw std::invalid_argument("dispersion result: corrupt run count");
  r.runs.resize(static_cast<std::size_t>(n));
  for (auto& run : r.runs) visit_run(get, run);
  rd.get(r.dt);
  rd.get(r.wall_z_m);
  if (!rd.done()) throw std::invalid_argument("dispersion result: trailing bytes");
  return r;
}

}  // namespace admix::pipeline::io
