// SPDX-License-Identifier: MIT
// Byte layout of an impact outcome (impact_outcome_bytes.hpp): the fields in declaration order,
// native sizes and byte order (a journal or shard is read back on the machines of one cluster).
#include "pipeline/io/impact_outcome_bytes.hpp"

#include "dem_micro/engine/byte_archive.hpp"

#include <stdexcept>

namespace admix::pipeline::io {
namespace {

constexpr std::uint32_t kLayout = 1;

template <class Archive, class Outcome>
void fields(Archive& a, Outcome& o) {
  auto& r = o.record;
  a(r.carrier_id), a(r.carrier_name), a(r.speed_m_s), a(r.direction), a(r.seed), a(r.n_primaries),
      a(r.primary_diameter_m), a(r.collision_number), a(r.gamma_ratio), a(r.carrier_descriptors),
      a(r.descriptor_names), a(r.damage_ratio), a(r.n_captured), a(r.capture_ratio), a(r.largest_fragment_fraction),
      a(r.n_fragments), a(r.fragment_sizes), a(r.free_fragment_sizes), a(r.largest_free_fragment_fraction),
      a(r.n_dbscan_clusters), a(r.normalised_peak_size), a(r.max_overlap_m), a(r.wall_s), a(r.steps);
  a(o.carrier_index), a(o.speed_index), a(o.direction_index), a(o.initial_contacts), a(o.broken_initial_fraction),
      a(o.particle_steps), a(o.engine_seconds), a(o.engine_cpu_seconds), a(o.dt), a(o.dt_bound);
  a(o.energy.checks), a(o.energy.step), a(o.energy.reference_J), a(o.energy.energy_J), a(o.energy.scale_J);
  a(o.at_max_steps);
}

}  // namespace

// GCC 12 at -O3 reports a false -Wstringop-overflow in std::vector<unsigned char>::insert as the
// archive grows from empty (the sizes it reasons about are the empty vector's).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overflow"
std::vector<std::uint8_t> encode_impact_outcome(const dem::ImpactOutcome& o) {
  dem::ByteWriter w;
  w.put(kLayout);
  auto put = [&w](const auto& v) { w.put(v); };
  fields(put, o);
  w.put(static_cast<std::uint64_t>(o.snapshots.size()));
  for (const dem::ParticleSnapshot& s : o.snapshots) {
    w.put(s.step);
    w.put(s.time);
    w.put(s.position);
    w.put(s.velocity);
  }
  return w.take();
}
#pragma GCC diagnostic pop

dem::ImpactOutcome decode_impact_outcome(std::span<const std::uint8_t> bytes) {
  dem::ByteReader r(bytes);
  if (r.get<std::uint32_t>() != kLayout)
    throw std::invalid_argument("impact outcome of another layout (written by another admix version)");
  dem::ImpactOutcome o;
  auto get = [&r](auto& v) { r.get(v); };
  fields(get, o);
  const auto n = r.get<std::uint64_t>();
  if (n > bytes.size()) throw std::invalid_argument("impact outcome: corrupt snapshot count");
  o.snapshots.resize(static_cast<std::size_t>(n));
  for (dem::ParticleSnapshot& s : o.snapshots) {
    r.get(s.step);
    r.get(s.time);
    r.get(s.position);
    r.get(s.velocity);
  }
  if (!r.done()) throw std::invalid_argument("impact outcome: trailing bytes");
  return o;
}

}  // namespace admix::pipeline::io
