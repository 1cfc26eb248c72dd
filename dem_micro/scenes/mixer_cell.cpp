// SPDX-License-Identifier: MIT
// The mixer's cell and the sizes of its load (mixer_cell.hpp).
#include "dem_micro/scenes/mixer_cell.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace admix::dem::mixer {

using V3 = Eigen::Vector3d;

void fail(const std::string& what) { throw std::invalid_argument("mixer: " + what); }
double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

double template_radius(const std::vector<V3>& primaries, double r) {
  double b = 0.0;
  for (const V3& x : primaries) b = std::max(b, x.norm() + r);
  return b;
}
double body_radius(const CarrierBody& c) {
  double b = 0.0;
  for (std::size_t k = 0; k < c.offsets.size(); ++k) b = std::max(b, c.offsets[k].norm() + c.radii[k]);
  return b;
}
double body_equivalent_radius(const CarrierBody& c, double density) {
  return std::cbrt(c.mass / density * 3.0 / (4.0 * std::numbers::pi));
}

std::vector<double> size_class_radii(double median, double gsd, int classes) {
  std::vector<double> r;
  for (int k = 0; k < classes; ++k) {
    const double q = (k + 0.5) / classes;
    // Inverse standard normal by bisection on erfc (classes are few; no library quantile needed
    // for one value each).
    double lo = -10.0, hi = 10.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (0.5 * std::erfc(-mid / std::numbers::sqrt2) < q ? lo : hi) = mid;
    }
    r.push_back(median * std::exp(std::log(gsd) * 0.5 * (lo + hi)));
  }
  return r;
}

double stand_in_radius(const MixerDef& d, std::size_t n_primaries) {
  return d.drug.radius * std::cbrt(static_cast<double>(n_primaries) / d.agglomerate_packing_fraction);
}

Cell make_cell(const MixerDef& d) {
  Cell c;
  if (d.kind == MixerKind::Couette) {
    const CouetteCell& cc = d.couette;
    c.volume = std::numbers::pi * (cc.outer_radius * cc.outer_radius - cc.inner_radius * cc.inner_radius) * cc.height;
    WallMotion spin;
    spin.rotation_axis = V3::UnitZ();
    spin.angular_velocity = cc.angular_velocity;
    spin.start_time = d.settle_time;
    spin.spin_up_time = cc.spin_up_time;
    WallDef inner{.name = "inner", .kind = WallKind::CylinderOutside, .point = V3::Zero(), .direction = V3::UnitZ(),
                  .radius = cc.inner_radius, .material = d.wall_material, .work_of_adhesion = d.wall_work_of_adhesion};
    inner.axial_min = 0.0;
    inner.axial_max = cc.height;
    WallDef outer = inner;
    outer.name = "outer";
    outer.kind = WallKind::CylinderInside;
    outer.radius = cc.outer_radius;
    (cc.rotate_outer ? outer : inner).motion = spin;
    WallDef bottom{.name = "bottom", .kind = WallKind::Plane, .point = V3::Zero(), .direction = V3::UnitZ(),
                   .material = d.wall_material, .work_of_adhesion = d.wall_work_of_adhesion};
    bottom.inner_radius = cc.inner_radius;
    bottom.outer_radius = cc.outer_radius;
    WallDef top = bottom;
    top.name = "top";
    top.point = V3(0.0, 0.0, cc.height);
    top.direction = -V3::UnitZ();
    c.walls = {inner, outer, bottom, top};
  } else {
    const VibratingCell& vc = d.vibrating;
    c.volume = vc.size.prod();
    WallMotion shake;
    shake.amplitude = vc.amplitude;
    shake.frequency = vc.frequency;
    shake.start_time = d.settle_time;
    c.walls = make_box_walls(V3::Zero(), vc.size, d.wall_material, d.wall_work_of_adhesion, shake, "cell");
  }
  return c;
}

V3 random_centre(const MixerDef& d, double b, SeededStream& rng) {
  if (d.kind == MixerKind::Couette) {
    const CouetteCell& cc = d.couette;
    const double r0 = cc.inner_radius + b, r1 = cc.outer_radius - b;
    const double r = std::sqrt(r0 * r0 + rng.uniform() * (r1 * r1 - r0 * r0));
    const double phi = 2.0 * std::numbers::pi * rng.uniform();
    return V3(r * std::cos(phi), r * std::sin(phi), rng.uniform(b, cc.height - b));
  }
  const V3& L = d.vibrating.size;
  return V3(rng.uniform(b, L.x() - b), rng.uniform(b, L.y() - b), rng.uniform(b, L.z() - b));
}

}  // namespace admix::dem::mixer
