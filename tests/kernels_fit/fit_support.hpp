// SPDX-License-Identifier: MIT
// Synthetic impact tables with known generating distributions, for the kernels_fit tests.
#pragma once

#include "kernels_fit/fit.hpp"
#include "kernels_fit/likelihoods.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace admix::fit::testing {

struct SyntheticGroup {
  int carrier_id = 0;
  std::string carrier_name = "sphere";
  double speed_m_s = 1.0;
  double collision_number = 1.0;
  double gamma_ratio = 1.0;
  std::vector<double> descriptors;
  std::vector<std::string> descriptor_names;
  int n_impacts = 30;
  int n_primaries = 200;
  FamilyParams capture{BoundedFamily::BetaBinomial, 2.0, 5.0, 0.0, 0.0, 200};
  FamilyParams largest{BoundedFamily::BetaBinomial, 4.0, 2.0, 0.0, 0.0, 200};
  double fragment_exponent = 2.0;  // secondary fragment sizes ~ s^-tau
  std::uint64_t seed = 7;
};

// Impacts of one group drawn from the stated families (counts consistent with the fractions).
std::vector<records::ImpactRecord> synthetic_impacts(const SyntheticGroup& g);

ImpactTable synthetic_table(const std::vector<SyntheticGroup>& groups, const std::string& source = "synthetic.h5");

// A plain sample from a family.
Sample synthetic_sample(const FamilyParams& p, int n, std::uint64_t seed, std::uint64_t replicate = 0);

}  // namespace admix::fit::testing
