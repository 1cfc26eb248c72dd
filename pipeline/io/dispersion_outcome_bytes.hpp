// SPDX-License-Identifier: MIT
// One carrier's dispersion test (dem::DispersionResult: the built unit and its runs at every
// speed, metrics, states) as bytes and back, bit for bit, for the sweep's journal and shard files
// (sweep_journal.hpp, pipeline/commands/sweep.hpp). Layout-versioned; decoding refuses another
// version or a truncated blob (std::invalid_argument).
#pragma once

#include "dem_micro/scenes/dispersion.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace admix::pipeline::io {

std::vector<std::uint8_t> encode_dispersion_result(const dem::DispersionResult& r);
dem::DispersionResult decode_dispersion_result(std::span<const std::uint8_t> bytes);

}  // namespace admix::pipeline::io
