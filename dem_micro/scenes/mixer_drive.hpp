// SPDX-License-Identifier: MIT
// The mixer's drive (internal to the mixer scene): the walls move, the blend is sampled every
// sample_interval (mixer_metrics.hpp: blend metrics, kinetic energy per role, wall work and St),
// particle frames are taken every snapshot_interval, the contact events are counted as collisions
// (mixer_stats.hpp), and checkpoints of everything gathered are written after samples
// (mixer_checkpoint.cpp) so that a resumed drive ends in the bits of an uninterrupted one.
#pragma once

#include "dem_micro/engine/byte_archive.hpp"
#include "dem_micro/scenes/mixer.hpp"
#include "dem_micro/scenes/mixer_stats.hpp"

#include <cstdint>
#include <vector>

namespace admix::dem::mixer {

class Drive {
 public:
  // The drive of a settled world: its clock and the walls' work start now, the events so far are dropped.
  Drive(const MixerDef& d, World& world, const MixerLayout& layout, bool with_drug);
  // Opens the drive with its first sample and frame, or continues from a checkpoint (std::invalid_argument
  // when it belongs to another definition or is corrupt).
  void start();
  void resume(const std::vector<std::uint8_t>& checkpoint);
  // Runs to the end of mix_time.
  void run(const MixerProgress& progress, const MixerCheckpoints& checkpoints);

  double settled_kinetic_energy_J = 0.0;  // carried through checkpoints
  std::vector<MixerSample> samples;
  std::vector<MixerFrame> frames;
  [[nodiscard]] double elapsed() const { return world_.time() - t_start_; }
  [[nodiscard]] records::CollisionStats collision_stats() const;

 private:
  void sample(bool first);
  void frame();
  [[nodiscard]] std::vector<double> identity() const;  // a checkpoint's definition
  void save(ByteWriter& w) const;  // a checkpoint
  const MixerDef& d_;
  World& world_;
  const MixerLayout& layout_;
  double t_start_ = 0.0;
  double work0_ = 0.0;       // the walls' work before the drive, J
  double w_contact_ = 0.0;   // work scale of one drug-drug contact (St), J
  std::int64_t c0_ = 0;      // drug-drug contacts at the start
  std::int64_t done_ = 0;    // steps of the drive run
  CollisionCounter counter_;
};

// Checkpoint pieces (mixer_checkpoint.cpp).
void put_sample(ByteWriter& w, const MixerSample& s);
void get_sample(ByteReader& r, MixerSample& s);
void put_frame(ByteWriter& w, const MixerFrame& f);
void get_frame(ByteReader& r, MixerFrame& f);

}  // namespace admix::dem::mixer
