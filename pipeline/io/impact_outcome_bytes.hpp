// SPDX-License-Identifier: MIT
// One impact's outcome (dem::ImpactOutcome: its table row, counts, time step, energy check and
// snapshots) as bytes and back, bit for bit, for the sweep's journal and shard files
// (sweep_journal.hpp, pipeline/commands/sweep.hpp): a sweep assembled from decoded outcomes
// writes the same result as one that computed them all. The bytes start with a layout version;
// decoding refuses another version or a truncated blob (std::invalid_argument).
#pragma once

#include "dem_micro/scenes/impact.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace admix::pipeline::io {

std::vector<std::uint8_t> encode_impact_outcome(const dem::ImpactOutcome& o);
dem::ImpactOutcome decode_impact_outcome(std::span<const std::uint8_t> bytes);

}  // namespace admix::pipeline::io
