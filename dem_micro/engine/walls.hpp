// SPDX-License-Identifier: MIT
// Walls with prescribed motion (docs/methods/contact.md#walls): infinite planes and coaxial cylinders
// (particles inside or outside), moved by a constant translation, a sinusoidal vibration per axis
// (x_k(t) = A_k [sin(2 pi f_k t + phi_k) - sin(phi_k)], so the wall starts where it is defined)
// and a rotation at constant angular velocity about an axis through a centre. A wall contact uses
// the particle-particle law with R* = R_particle, m* = m_particle and the wall's own material.
#pragma once

#include "dem_micro/contact/contact_law.hpp"

#include <Eigen/Geometry>

#include <limits>
#include <string>
#include <vector>

namespace admix::dem {

enum class WallKind {
  Plane,            // half-space boundary: particles on the side the normal points to
  CylinderInside,   // particles inside a cylinder of the given radius (a drum, the outer wall of a Couette cell)
  CylinderOutside,  // particles outside it (the inner wall of a Couette cell)
};

struct WallMotion {
  Vec3 velocity = Vec3::Zero();   // constant translation, m/s
  Vec3 amplitude = Vec3::Zero();  // vibration amplitude per axis, m
  Vec3 frequency = Vec3::Zero();  // vibration frequency per axis, Hz
  Vec3 phase = Vec3::Zero();      // vibration phase per axis, rad
  Vec3 rotation_axis = Vec3::UnitZ();
  Vec3 rotation_centre = Vec3::Zero();  // a point on the rotation axis at t = 0 (it moves with the translation)
  double angular_velocity = 0.0;         // rad/s about rotation_axis (right-handed)
  // The motion starts at start_time (the wall rests where it is defined before it) and the
  // rotation reaches angular_velocity by a linear spin-up over spin_up_time: angle
  // omega t'^2 / (2 T) for t' = t - start_time < T, then omega (t' - T / 2).
  double start_time = 0.0;               // s
  double spin_up_time = 0.0;             // s
};

struct WallDef {
  std::string name = "wall";
  WallKind kind = WallKind::Plane;
  Vec3 point = Vec3::Zero();        // a point of the plane, or a point of the cylinder axis
  Vec3 direction = Vec3::UnitZ();   // plane normal (towards the particles) or cylinder axis
  double radius = 0.0;              // cylinder radius, m
  Material material{};
  double work_of_adhesion = 0.0;    // Gamma of the wall surface with itself; pairs use sqrt(Gamma_p Gamma_w)
  WallMotion motion{};
  // Finite walls. A cylinder spans the axial coordinate s = (x - point).direction in
  // [axial_min, axial_max]; a plane is the annulus inner_radius <= |in-plane offset from point| <=
  // outer_radius. A sphere whose centre projects outside the extent does not touch the wall (rims
  // and edges carry no contact: a closed cell, where the walls meet, never lets a particle reach
  // one). The defaults are infinite walls.
  double axial_min = -std::numeric_limits<double>::infinity();
  double axial_max = std::numeric_limits<double>::infinity();
  double inner_radius = 0.0;
  double outer_radius = std::numeric_limits<double>::infinity();
};

// The wall at time t: geometry and the rigid motion that gives the surface velocity.
struct WallState {
  Vec3 point = Vec3::Zero();
  Vec3 direction = Vec3::UnitZ();
  Vec3 centre = Vec3::Zero();        // current rotation centre
  Vec3 velocity = Vec3::Zero();      // translational velocity
  Vec3 omega = Vec3::Zero();         // angular velocity vector
  double angle = 0.0;                // rotation angle about the rotation axis so far, rad
  [[nodiscard]] Vec3 surface_velocity(const Vec3& x) const { return velocity + omega.cross(x - centre); }
};

// Throws std::invalid_argument naming the wall for a zero direction, a cylinder radius <= 0, a
// bad material, a negative frequency or an empty extent.
void validate_wall(const WallDef& w);
WallState wall_state(const WallDef& w, double t);

// The six inward-facing planes of the box [lo, hi] (names "<name>-x", "<name>+x", ...), all with
// the given material and motion: a box is a set of planes (a moving box moves rigidly).
std::vector<WallDef> make_box_walls(const Vec3& lo, const Vec3& hi, const Material& material,
                                    double work_of_adhesion = 0.0, const WallMotion& motion = {},
                                    const std::string& name = "box");

// Overlap of a sphere (centre x, radius r) with a wall and the unit normal from the sphere to
// the wall (the contact law's n, with the wall as body j); delta = -infinity where the centre
// projects outside a finite wall's extent.
struct WallGap {
  double delta = 0.0;
  Vec3 n = Vec3::UnitZ();
};
WallGap wall_gap(const WallDef& w, const WallState& s, const Vec3& x, double r);

// A wall at rest this step (a static plate, a moving wall before its start time) has zero surface
// velocity and spin: every term of its power is +-0.
inline bool wall_at_rest(const WallState& ws) {
  return (ws.velocity.array() == 0.0).all() && (ws.omega.array() == 0.0).all();
}

}  // namespace admix::dem
