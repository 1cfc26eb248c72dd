// SPDX-License-Identifier: MIT
// Plane slicing of a triangle mesh into segments, then ray-segment intersection per sample angle.
#include "dem_micro/shapes/section_profile.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace admix::dem::shapes {
namespace {

struct Point2 {
  double x, y;
};

double cross2(const Point2& a, const Point2& b) { return a.x * b.y - a.y * b.x; }

}  // namespace

std::vector<double> central_section_profile(const TriangleMesh& mesh, const Vec3& centre, const Vec3& e1,
                                            const Vec3& e2, int samples) {
  if (samples < 8) throw ShapeError("section profile needs at least 8 samples, got " + std::to_string(samples));
  const Vec3 e3 = e1.cross(e2);
  const double two_pi = 2.0 * std::numbers::pi;
  const double dtheta = two_pi / samples;
  std::vector<double> r(static_cast<size_t>(samples), -1.0);
  for (const auto& f : mesh.faces) {
    Vec3 p[3];
    double s[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = mesh.vertices[f[k]] - centre;
      s[k] = p[k].dot(e3);
    }
    // Half-open side test (s >= 0 is "above") so that vertices lying in the plane are shared
    // consistently by their neighbours and the cut stays a closed polygon.
    Point2 ends[2];
    int count = 0;
    for (int k = 0; k < 3 && count < 2; ++k) {
      const int j = (k + 1) % 3;
      if ((s[k] >= 0.0) == (s[j] >= 0.0)) continue;
      const double t = s[k] / (s[k] - s[j]);
      const Vec3 q = p[k] + t * (p[j] - p[k]);
      ends[count++] = Point2{q.dot(e1), q.dot(e2)};
    }
    if (count != 2) continue;
    const Point2 a = ends[0], b = ends[1];
    const Point2 ab{b.x - a.x, b.y - a.y};
    double ta = std::atan2(a.y, a.x), tb = std::atan2(b.y, b.x);
    if (ta < 0.0) ta += two_pi;
    if (tb < 0.0) tb += two_pi;
    // A segment of a star-shaped cut subtends less than pi: take the shorter arc.
    double lo = std::min(ta, tb), hi = std::max(ta, tb);
    if (hi - lo > std::numbers::pi) {
      const double t = hi;
      hi = lo + two_pi;
      lo = t;
    }
    const long k0 = static_cast<long>(std::ceil(lo / dtheta - 1e-9));
    const long k1 = static_cast<long>(std::floor(hi / dtheta + 1e-9));
    for (long k = k0; k <= k1; ++k) {
      const double theta = k * dtheta;
      const Point2 u{std::cos(theta), std::sin(theta)};
      const double denom = cross2(u, ab);
      if (denom == 0.0) continue;  // ray parallel to the segment: its end points give the hit
      const double rad = cross2(a, ab) / denom;
      if (!(rad > 0.0)) continue;
      const size_t idx = static_cast<size_t>(((k % samples) + samples) % samples);
      if (rad > r[idx]) r[idx] = rad;
    }
  }
  for (int k = 0; k < samples; ++k) {
    if (!(r[k] > 0.0)) {
      throw ShapeError("central section has no boundary at angle " + std::to_string(k * dtheta) +
                       " rad: the mesh is not star-shaped from the section centre");
    }
  }
  return r;
}

ProfileRoughness profile_roughness(const std::vector<double>& profile, double reference) {
  if (profile.empty()) throw ShapeError("roughness of an empty profile");
  double sa = 0.0, s2 = 0.0;
  for (double v : profile) {
    const double d = v - reference;
    sa += std::abs(d);
    s2 += d * d;
  }
  const double n = static_cast<double>(profile.size());
  return {sa / n, std::sqrt(s2 / n)};
}

std::vector<double> fourier_descriptors(const std::vector<double>& profile, int n_max) {
  const size_t count = profile.size();
  if (count < static_cast<size_t>(2 * n_max + 1)) {
    throw ShapeError("profile of " + std::to_string(count) + " samples cannot resolve mode " + std::to_string(n_max));
  }
  double mean = 0.0;
  for (double v : profile) mean += v;
  mean /= static_cast<double>(count);
  std::vector<double> d(static_cast<size_t>(n_max) + 1, 0.0);
  d[0] = 1.0;
  const double dtheta = 2.0 * std::numbers::pi / static_cast<double>(count);
  for (int n = 1; n <= n_max; ++n) {
    double a = 0.0, b = 0.0;
    for (size_t k = 0; k < count; ++k) {
      const double t = n * dtheta * static_cast<double>(k);
      a += profile[k] * std::cos(t);
      b += profile[k] * std::sin(t);
    }
    a *= 2.0 / static_cast<double>(count);
    b *= 2.0 / static_cast<double>(count);
    d[n] = std::sqrt(a * a + b * b) / mean;
  }
  return d;
}

}  // namespace admix::dem::shapes
