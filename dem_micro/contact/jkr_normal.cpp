// SPDX-License-Identifier: MIT
// The JKR normal law (Johnson, Kendall & Roberts 1971, Proc. R. Soc. A 324:301,
// doi:10.1098/rspa.1971.0141), in the overlap form of docs/methods/contact.md, SI units:
//   delta(a) = a^2 / R* - c sqrt(a),           c = sqrt(2 pi Gamma / E*)
//   F_ne(a)  = 4 E* a^3 / (3 R*) - 2 E* c a^(3/2)   (= ... - sqrt(8 pi Gamma E* a^3))
// With s = sqrt(a) the overlap equation is the depressed quartic
//   f(s) = s^4 - c R* s - R* delta = 0,
// convex in s, with its minimum at s_min = (c R* / 4)^(1/3) (a = a_min = a0 / 6^(2/3),
// delta = -delta_C). The stable (attached) branch is the larger root s >= s_min.
// Closed form (Ferrari): s^4 + p s + q = 0 with p = -c R*, q = -R* delta factorises once m solves
// the resolvent cubic m^3 + R* delta m - c^2 R*^2 / 8 = 0 (unique positive root m); with
// w = sqrt(2 m) the stable root is s = (w + sqrt(2 c R* / w - w^2)) / 2.
// Energy on the attached branch: U(delta) = Phi(a(delta)) - Phi(a_min) with
//   Phi(a) = E* [8 a^5 / (15 R*^2) - 4 c a^(7/2) / (3 R*) + c^2 a^2 / 2],  Phi'(a) = F_ne(a) delta'(a),
// so dU/d delta = F_ne and U(-delta_C) = 0. Gamma = 0 is Hertz (Hertz 1882): a = sqrt(R* delta),
// F_ne = (4/3) E* sqrt(R*) delta^(3/2), U = (8/15) E* sqrt(R*) delta^(5/2), and skips the solve.
#include "dem_micro/contact/contact_law.hpp"

#include "dem_micro/contact/contact_laws.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace admix::dem {
namespace {

double adhesion_c(const PairMaterial& pm) {
  return std::sqrt(2.0 * std::numbers::pi * pm.gamma / pm.E_star);
}

// Closed-form stable root s of s^4 - cR s - R delta = 0 (delta > -delta_C, Gamma > 0).
double stable_root_closed_form(double cR, double Rdelta) {
  // Resolvent cubic m^3 + P m + Q = 0.
  const double P = Rdelta;
  const double Q = -cR * cR / 8.0;
  const double D = 0.25 * Q * Q + P * P * P / 27.0;
  double m;
  if (D >= 0.0) {
    // One real root. m = u + v with u v = -P/3, u^3 + v^3 = -Q; written as -Q / (u^2 - u v + v^2)
    // so that nothing cancels when P >> |Q|^(2/3) (deep Hertz-like overlaps).
    const double u = std::cbrt(-0.5 * Q + std::sqrt(D));
    const double v = -P / (3.0 * u);
    m = -Q / (u * u - u * v + v * v);
  } else {
    // Three real roots (P < 0); their sum is zero and their product -Q > 0, so exactly one is
    // positive: the largest, from the trigonometric form.
    const double r = std::sqrt(-P / 3.0);
    const double arg = std::clamp(1.5 * Q / P / r, -1.0, 1.0);
    m = 2.0 * r * std::cos(std::acos(arg) / 3.0);
  }
  const double w = std::sqrt(2.0 * m);
  const double disc = std::max(2.0 * cR / w - w * w, 0.0);
  return 0.5 * (w + std::sqrt(disc));
}

}  // namespace

double jkr_overlap(const PairMaterial& pm, const JkrScale& js, double a) {
  return a * a / js.R_star - adhesion_c(pm) * std::sqrt(a);
}

double jkr_force(const PairMaterial& pm, const JkrScale& js, double a) {
  const double c = adhesion_c(pm);
  return pm.E_star * (4.0 * a * a * a / (3.0 * js.R_star) - 2.0 * c * a * std::sqrt(a));
}

namespace detail {

double jkr_stable_root_closed(const JkrScale& js, double delta) {
  const double R = js.R_star;
  const double cR = js.c_jkr * R;
  const double Rdelta = R * delta;
  auto f = [&](double s) { return s * s * s * s - cR * s - Rdelta; };
  auto fp = [&](double s) { return 4.0 * s * s * s - cR; };
  double s = stable_root_closed_form(cR, Rdelta);
  // Polish the closed form with at most two Newton steps, each kept only if it lowers |f|:
  // near the fold (f' -> 0) a step could otherwise jump off the branch.
  for (int it = 0; it < 2; ++it) {
    const double d = fp(s);
    if (!(d > 0.0)) {
      break;
    }
    const double s_new = s - f(s) / d;
    if (!(s_new >= js.s_min) || !(std::abs(f(s_new)) < std::abs(f(s)))) {
      break;
    }
    s = s_new;
  }
  return std::max(s, js.s_min);
}

}  // namespace detail

double jkr_contact_radius(const PairMaterial& pm, const JkrScale& js, double delta, double a_guess) {
  if (pm.gamma <= 0.0) {
    return delta > 0.0 ? std::sqrt(js.R_star * delta) : 0.0;
  }
  if (delta <= -js.delta_C) {
    return js.a_min;
  }
  const double s = detail::jkr_stable_root(js, delta, a_guess > 0.0 ? std::sqrt(a_guess) : 0.0);
  return s * s;
}

JkrPoint jkr_point(const PairMaterial& pm, const JkrScale& js, double delta, double a_guess) {
  return detail::jkr_point_warm(pm, js, delta, a_guess > 0.0 ? std::sqrt(a_guess) : 0.0);
}

double jkr_energy(const PairMaterial& pm, const JkrScale& js, double delta) {
  const double R = js.R_star;
  if (pm.gamma <= 0.0) {
    return delta > 0.0 ? (8.0 / 15.0) * pm.E_star * std::sqrt(R) * delta * delta * std::sqrt(delta) : 0.0;
  }
  if (delta <= -js.delta_C) {
    return 0.0;
  }
  const double c = adhesion_c(pm);
  auto phi = [&](double a) {
    const double a2 = a * a;
    return pm.E_star * (8.0 * a2 * a2 * a / (15.0 * R * R) - 4.0 * c * a2 * a * std::sqrt(a) / (3.0 * R) +
                        0.5 * c * c * a2);
  };
  const double a = jkr_contact_radius(pm, js, delta, 0.0);
  return phi(a) - phi(js.a_min);
}

}  // namespace admix::dem
