// SPDX-License-Identifier: MIT
// Verification problems of DESIGN.md §8 (see pbm_cases.hpp).
#include "pbm_cases.hpp"

namespace admix::pbm::cases {
namespace {

records::KernelSet no_capture_set() {
  ParametricKernel k;
  k.capture_family = records::BoundedFamily::ZeroOneInflatedBeta;
  k.capture_p0 = 1.0;
  return make_kernel_set({k});
}

Problem base(double t) {
  Problem p;
  p.population.n_carriers = 1e12;
  p.population.finite_size_correction = false;
  p.population.types[0].first_layer_capacity = -1.0;
  p.output_times = {t};
  return p;
}

}  // namespace

Problem scission(int n, double t) {
  Problem p = base(t);
  p.population.cluster_sizes = {n};
  p.population.cluster_per_carrier = {1.0};
  p.rates.impact = 1.0;
  p.rates.impact_min_size = 2;
  p.rates.selection_offset = 1.0;
  p.rates.selection_exponent = 1.0;
  p.kernels.set = no_capture_set();
  p.kernels.fragment_law = FragmentLaw::BinaryUniform;
  return p;
}

Problem ziff_mcgrady(int n, double exponent, double t) {
  Problem p = scission(n, t);
  p.rates.selection_offset = 0.0;
  p.rates.selection_scale = n;
  p.rates.selection_exponent = exponent;
  return p;
}

Problem redeposition(double kd, double t) {
  Problem p = base(t);
  p.population.types[0].initial_loads = {0.0, 40.0};
  p.population.types[0].initial_probability = {0.5, 0.5};
  p.rates.detachment = kd;
  p.rates.redeposit_fraction = 1.0;
  p.carrier_grid.top = 160;
  return p;
}

Problem exchange(double q, double nu, double t, double n_carriers) {
  Problem p = base(t);
  if (n_carriers > 0.0) {
    p.population.n_carriers = n_carriers;
    p.population.finite_size_correction = true;
  }
  p.population.types[0].initial_loads = {0.0, 20.0};
  p.population.types[0].initial_probability = {0.5, 0.5};
  p.rates.exchange = nu;
  p.rates.exchange_transfer = q;
  p.carrier_grid.top = 80;
  return p;
}

Problem full_capture(int n0, double a0, double rate, double t) {
  Problem p = base(t);
  p.population.cluster_sizes = {n0};
  p.population.cluster_per_carrier = {a0};
  p.rates.impact = rate;
  ParametricKernel k;
  k.capture_family = records::BoundedFamily::ZeroOneInflatedBeta;
  k.capture_p1 = 1.0;
  k.n_primaries = n0;
  p.kernels.set = make_kernel_set({k});
  return p;
}

Problem beta_binomial(int n0, double alpha, double beta, double a0, double t) {
  Problem p = base(t);
  p.population.cluster_sizes = {n0};
  p.population.cluster_per_carrier = {a0};
  p.rates.impact = 1.0;
  p.rates.impact_min_size = n0;  // fragments do not hit carriers again
  ParametricKernel k;
  k.capture_family = records::BoundedFamily::BetaBinomial;
  k.capture_alpha = alpha;
  k.capture_beta = beta;
  k.largest_family = records::BoundedFamily::Beta;
  k.largest_alpha = 1.0;
  k.largest_beta = 3.0;
  k.n_primaries = n0;
  p.kernels.set = make_kernel_set({k});
  p.cluster_grid.exact_up_to = n0;  // fragments stay on exact pivots below n0
  return p;
}

double sum_moment(const MeanFieldResult& r, std::size_t sample, double power, double unit) {
  double s = 0.0;
  const auto& a = r.cluster_distribution[sample];
  for (std::size_t l = 0; l < a.size(); ++l) s += std::pow(r.cluster_pivots[l] / unit, power) * a[l];
  return s;
}

}  // namespace admix::pbm::cases
