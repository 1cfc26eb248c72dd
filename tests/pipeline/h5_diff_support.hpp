// SPDX-License-Identifier: MIT
// Dataset-by-dataset comparison of two HDF5 result files, for the tests that a resumed, sharded
// or MPI sweep writes the same result as one uninterrupted run: every dataset of either file,
// its shape, type class and bytes (strings by value), timings aside.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace admix::pipeline::test_support {

struct H5Diff {
  std::size_t compared = 0;             // datasets present in both and compared
  std::vector<std::string> differing;   // paths whose shape, type or values differ
  std::vector<std::string> only_in_a, only_in_b;
  bool same() const { return differing.empty() && only_in_a.empty() && only_in_b.empty(); }
  std::string report() const;
};

// Wall-clock datasets of admix results, left out by default (a resumed or merged run differs
// there and only there).
const std::set<std::string>& timing_names();

// Datasets whose last path component is in `ignore` are listed but not compared.
H5Diff diff_h5(const std::filesystem::path& a, const std::filesystem::path& b,
               const std::set<std::string>& ignore = timing_names());

}  // namespace admix::pipeline::test_support
