// SPDX-License-Identifier: MIT
// Profile-likelihood intervals for the shape parameters a, b of a bounded family (Cox and Hinkley
// 1974, Theoretical Statistics, §9.3; Pawitan 2001, In All Likelihood, §3.4):
//   l_p(a) = max_b l(a, b),   interval = {a : 2 [l(a_hat, b_hat) - l_p(a)] <= chi2_1(level)},
// and the same for b with a profiled out. The inflation probabilities p0, p1 of the zero/one-
// inflated Beta factor out of the likelihood, so they stay at their MLE. The interval ends are
// roots of the likelihood-ratio statistic, bracketed by outward steps on log a and solved with
// TOMS 748 (Alefeld, Potra and Shi 1995, ACM TOMS 21:327); the inner maximisation is Brent's
// method on log b. No random numbers: the intervals depend on the sample only.
// Why not BCa here: the MLE of a Beta shape from a few tens of points is skewed and biased
// upwards, and BCa then undercovers (about 90 % at n = 30 for a 95 % interval); the likelihood-
// ratio interval is invariant under reparametrisation and keeps its level there.
#pragma once

#include "kernels_fit/likelihoods.hpp"
#include "records/kernel_record.hpp"

namespace admix::fit {

struct ProfileInterval {
  records::Interval interval;
  bool ok = false;  // false: the profile could not be bracketed or solved (use another method)
};

// Interval of a (`which` = 0) or b (`which` = 1) at the MLE `mle` of a sample with unit weights.
// `se_log` is a rough standard error of log a (or log b), the first bracketing step.
ProfileInterval profile_shape_interval(const FamilyParams& mle, const Sample& s, int which, double confidence,
                                       double se_log);

// Interval of the mean (`which` = 0) or variance (1) of a plain Beta fit by the same inversion,
// in the (mean, precision) parametrisation. Other families: ok = false.
ProfileInterval profile_moment_interval(const FamilyParams& mle, const Sample& s, int which, double confidence);

}  // namespace admix::fit
