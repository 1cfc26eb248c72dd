// SPDX-License-Identifier: MIT
// Maximum-likelihood fitting of the bounded families with a bounded, damped Newton method
// (Levenberg-Marquardt regularised Newton steps projected onto a box; Nocedal and Wright,
// Numerical Optimization, 2nd ed., §§4, 16.7). Shape parameters are optimised as log a, log b,
// where the Beta log-likelihood stays concave and the beta-binomial's is well scaled; analytic
// gradients and Hessians use digamma and trigamma (Boost.Math). The zero/one inflation has the
// closed-form MLE p0 = n0 / n, p1 = n1 / n, and the Beta part is then fitted to the interior.
#pragma once

#include "kernels_fit/likelihoods.hpp"

#include <Eigen/Dense>

#include <functional>
#include <string>
#include <vector>

namespace admix::fit {

// f(u) and, when the pointers are set, its gradient and Hessian.
using Objective = std::function<double(const Eigen::VectorXd& u, Eigen::VectorXd* gradient,
                                       Eigen::MatrixXd* hessian)>;

struct OptimiserOptions {
  int max_iterations = 200;
  double gradient_tolerance = 1e-10;  // on the objective per unit weight
  double step_tolerance = 1e-12;
};

struct OptimiserResult {
  Eigen::VectorXd u;
  double value = 0.0;
  int iterations = 0;
  bool converged = false;
  bool at_bound = false;
};

// Minimises f over lower <= u <= upper.
OptimiserResult minimise_bounded(const Objective& f, Eigen::VectorXd u0, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper, const OptimiserOptions& options = {});

// Range of the shape parameters a, b of every fit (precision a + b up to 2e5: beyond that a
// beta-binomial is a binomial for any agglomerate size in use).
inline constexpr double kShapeMin = 1e-3;
inline constexpr double kShapeMax = 1e5;

struct FamilyFit {
  FamilyParams params;
  bool admissible = false;      // the family can describe this sample
  std::string reason;           // why not, when not admissible
  double log_likelihood = 0.0;  // native scale (density for Beta parts, probability for counts)
  double log_likelihood_common = 0.0;  // common count scale when the sample has counts
  double aic = 0.0;             // 2 k - 2 log_likelihood_common
  Eigen::MatrixXd covariance;   // inverse observed information over the free parameters
  bool converged = false;
  bool at_bound = false;
  int iterations = 0;
};

// Maximum-likelihood fit of one family to a weighted sample (weights: see likelihoods.hpp).
// `with_covariance` = false skips the observed information (bootstrap refits).
FamilyFit fit_family(BoundedFamily family, const Sample& s, const std::vector<double>& w,
                     bool with_covariance = true);

}  // namespace admix::fit
