// SPDX-License-Identifier: MIT
// Checkpoints of the mixer's drive (mixer_drive.hpp): the run's identity, the world's state
// (World::save_state), the drive's clock and sums, the samples and frames gathered, and the
// collision counter, as bytes (byte_archive.hpp).
#include "dem_micro/scenes/mixer_cell.hpp"
#include "dem_micro/scenes/mixer_drive.hpp"

#include <algorithm>
#include <stdexcept>

namespace admix::dem::mixer {
namespace {
// The format is in the magic: "admixmx2" since the collision counter keeps each touch's end
// (format 1, "admixmix", held contact begins only).
constexpr std::uint64_t kCheckpointMagic = 0x61646d69786d7832ULL;      // "admixmx2"
constexpr std::uint64_t kCheckpointMagicFormat1 = 0x61646d69786d6978ULL;  // "admixmix"

}  // namespace

void put_sample(ByteWriter& w, const MixerSample& s) {
  w.put(std::vector<double>{s.time, s.mixing_index, s.sac_percent, s.coated_fraction, s.damage_ratio,
                            s.coordination_ratio, s.free_fraction, s.wall_work_J, s.stokes});
  w.put(std::vector<std::int64_t>{s.step, s.n_drug, s.n_attached, s.n_direct, s.n_indirect, s.drug_drug,
                                  s.drug_carrier, s.fines_fines, s.fines_carrier, s.fines_drug, s.carrier_carrier,
                                  s.n_free_clusters, s.largest_free_cluster, s.n_dbscan_clusters, s.n_lumps,
                                  s.largest_lump});
  w.put(s.layer_counts);
  w.put(s.load);
  w.put(s.free_cluster_sizes);
  w.put(std::vector<double>(s.ke_translational.begin(), s.ke_translational.end()));
  w.put(std::vector<double>(s.ke_rotational.begin(), s.ke_rotational.end()));
}

void get_sample(ByteReader& r, MixerSample& s) {
  const auto d = r.get<std::vector<double>>();
  const auto i = r.get<std::vector<std::int64_t>>();
  if (d.size() != 9 || i.size() != 16) throw std::invalid_argument("checkpoint: corrupt mixer sample");
  s.time = d[0], s.mixing_index = d[1], s.sac_percent = d[2], s.coated_fraction = d[3], s.damage_ratio = d[4];
  s.coordination_ratio = d[5], s.free_fraction = d[6], s.wall_work_J = d[7], s.stokes = d[8];
  auto n = [&](std::size_t k) { return static_cast<int>(i[k]); };
  s.step = i[0], s.n_drug = n(1), s.n_attached = n(2), s.n_direct = n(3), s.n_indirect = n(4);
  s.drug_drug = i[5], s.drug_carrier = i[6], s.fines_fines = i[7], s.fines_carrier = i[8], s.fines_drug = i[9];
  s.carrier_carrier = i[10], s.n_free_clusters = n(11), s.largest_free_cluster = n(12), s.n_dbscan_clusters = n(13);
  s.n_lumps = n(14), s.largest_lump = n(15);
  r.get(s.layer_counts);
  r.get(s.load);
  r.get(s.free_cluster_sizes);
  const auto kt = r.get<std::vector<double>>();
  const auto kr = r.get<std::vector<double>>();
  if (kt.size() != 4 || kr.size() != 4) throw std::invalid_argument("checkpoint: corrupt mixer sample");
  std::copy(kt.begin(), kt.end(), s.ke_translational.begin());
  std::copy(kr.begin(), kr.end(), s.ke_rotational.begin());
}

void put_frame(ByteWriter& w, const MixerFrame& f) {
  w.put(f.step);
  w.put(f.time);
  w.put(f.position);
  w.put(f.velocity);
  w.put(f.body_position);
  w.put(static_cast<std::uint64_t>(f.body_orientation.size()));
  for (const auto& q : f.body_orientation) w.put(q);
  w.put(f.wall_angle);
  w.put(f.wall_shift);
}

void get_frame(ByteReader& r, MixerFrame& f) {
  r.get(f.step);
  r.get(f.time);
  r.get(f.position);
  r.get(f.velocity);
  r.get(f.body_position);
  f.body_orientation.resize(r.get<std::uint64_t>());
  for (auto& q : f.body_orientation) r.get(q);
  r.get(f.wall_angle);
  r.get(f.wall_shift);
}

std::vector<double> Drive::identity() const {
  // A state from another definition is refused.
  return {static_cast<double>(world_.n_particles()), world_.dt(), d_.mix_time, d_.sample_interval, d_.snapshot_interval,
          static_cast<double>(d_.seed), d_.collision_gap_fraction};
}

void Drive::save(ByteWriter& w) const {
  w.put(kCheckpointMagic);
  w.put(identity());
  w.put(world_.save_state());
  w.put(done_);
  w.put(t_start_);
  w.put(work0_);
  w.put(c0_);
  w.put(settled_kinetic_energy_J);
  w.put(static_cast<std::uint64_t>(samples.size()));
  for (const MixerSample& x : samples) put_sample(w, x);
  w.put(static_cast<std::uint64_t>(frames.size()));
  for (const MixerFrame& f : frames) put_frame(w, f);
  counter_.save(w);
}

void Drive::resume(const std::vector<std::uint8_t>& checkpoint) {
  ByteReader r(checkpoint);
  const auto magic = r.get<std::uint64_t>();
  if (magic == kCheckpointMagicFormat1)
    fail("the checkpoint is of an older format (1, before collisions were told from contact begins): run the mixer again");
  if (magic != kCheckpointMagic) fail("the resume file is not a mixer checkpoint");
  if (r.get<std::vector<double>>() != identity())
    fail("the checkpoint belongs to another mixer definition (particles, time step, times, seed or collision rule differ)");
  world_.load_state(r.get<std::vector<std::uint8_t>>());
  r.get(done_);
  r.get(t_start_);
  r.get(work0_);
  r.get(c0_);
  r.get(settled_kinetic_energy_J);
  samples.resize(r.get<std::uint64_t>());
  for (MixerSample& x : samples) get_sample(r, x);
  frames.resize(r.get<std::uint64_t>());
  for (MixerFrame& f : frames) get_frame(r, f);
  counter_.load(r);
  if (!r.done()) fail("the checkpoint has trailing bytes");
}

}  // namespace admix::dem::mixer
