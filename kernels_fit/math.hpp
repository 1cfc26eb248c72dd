// SPDX-License-Identifier: MIT
// The special functions of the fits (Boost.Math), evaluated in double precision throughout.
// Boost's default policy promotes double arguments to long double, which costs a factor of several
// in the inversion samplers and the digamma/trigamma sums of every bootstrap refit, and buys
// nothing at the tolerances used here. One policy for all calls keeps the numbers reproducible.
#pragma once

#include <boost/math/policies/policy.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <boost/math/special_functions/trigamma.hpp>

namespace admix::fit::math {

using Policy = boost::math::policies::policy<boost::math::policies::promote_double<false>>;

inline double lgamma(double x) { return boost::math::lgamma(x, Policy()); }
inline double digamma(double x) { return boost::math::digamma(x, Policy()); }
inline double trigamma(double x) { return boost::math::trigamma(x, Policy()); }
inline double ibeta(double a, double b, double x) { return boost::math::ibeta(a, b, x, Policy()); }
inline double ibeta_inv(double a, double b, double p) { return boost::math::ibeta_inv(a, b, p, Policy()); }
inline double lbeta(double a, double b) { return lgamma(a) + lgamma(b) - lgamma(a + b); }

}  // namespace admix::fit::math
