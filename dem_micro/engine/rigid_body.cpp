// SPDX-License-Identifier: MIT
// Rigid-body integrator: velocity Verlet for the centre of mass and the NO_SQUISH free-rotor
// splitting (Miller et al. 2002, J. Chem. Phys. 116:8649, sequence 3,2,1,2,3) for the
// orientation; see rigid_body.hpp for the scheme and its properties.
#include "dem_micro/engine/rigid_body.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace admix::dem {
namespace {

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

// Exact flow of the free rotor about body axis k alone for time t (Miller et al. 2002, eq. 21 in
// their permutation-matrix form): the body turns by phi = t Lb_k / I_k about its axis k, so
// q <- q (cos(phi/2), sin(phi/2) e_k); a space-fixed vector's body components turn by -phi.
// Lb is tracked here rather than recomputed from q so that each sub-step is one exact rotation.
void rotor_step(Eigen::Quaterniond& q, Vec3& lb, const Vec3& inertia, int k, double t) {
  const int i = (k + 1) % 3;  // (k, i, j) cyclic: e_i -> cos e_i + sin e_j under +phi about e_k
  const int j = (k + 2) % 3;
  const double phi = t * lb[k] / inertia[k];
  const double c = std::cos(phi);
  const double s = std::sin(phi);
  const double li = lb[i];
  const double lj = lb[j];
  lb[i] = c * li + s * lj;
  lb[j] = -s * li + c * lj;
  const double ch = std::cos(0.5 * phi);
  const double sh = std::sin(0.5 * phi);
  Eigen::Quaterniond r(ch, 0.0, 0.0, 0.0);
  r.vec()[k] = sh;
  q = q * r;
}

}  // namespace

RigidBodyState make_rigid_body(double mass, const Vec3& principal_inertia, const Vec3& position,
                               const Eigen::Quaterniond& orientation, const Vec3& velocity,
                               const Vec3& angular_velocity) {
  if (!positive_finite(mass)) {
    std::ostringstream os;
    os << "rigid body: mass must be > 0 and finite (got " << mass << ")";
    throw std::invalid_argument(os.str());
  }
  for (int k = 0; k < 3; ++k) {
    if (!positive_finite(principal_inertia[k])) {
      std::ostringstream os;
      os << "rigid body: principal moment " << k + 1 << " must be > 0 and finite (got " << principal_inertia[k]
         << ")";
      throw std::invalid_argument(os.str());
    }
  }
  const double qn = orientation.norm();
  if (!positive_finite(qn) || !orientation.coeffs().allFinite()) {
    throw std::invalid_argument("rigid body: orientation quaternion must be non-zero and finite");
  }
  if (!position.allFinite() || !velocity.allFinite() || !angular_velocity.allFinite()) {
    throw std::invalid_argument("rigid body: position, velocity and angular velocity must be finite");
  }
  RigidBodyState s;
  s.mass = mass;
  s.principal_inertia = principal_inertia;
  s.position = position;
  s.velocity = velocity;
  s.orientation = orientation.normalized();
  const Eigen::Matrix3d r = s.orientation.toRotationMatrix();
  // L = R I R^T w
  s.angular_momentum = r * principal_inertia.cwiseProduct(r.transpose() * angular_velocity);
  return s;
}

RigidBodyState make_sphere_body(double mass, double radius, const Vec3& position, const Vec3& velocity,
                                const Vec3& angular_velocity) {
  if (!positive_finite(radius)) {
    std::ostringstream os;
    os << "rigid body: sphere radius must be > 0 and finite (got " << radius << ")";
    throw std::invalid_argument(os.str());
  }
  const double i = 0.4 * mass * radius * radius;
  return make_rigid_body(mass, Vec3::Constant(i), position, Eigen::Quaterniond::Identity(), velocity,
                         angular_velocity);
}

Eigen::Matrix3d rotation_matrix(const RigidBodyState& s) { return s.orientation.toRotationMatrix(); }

Vec3 body_angular_momentum(const RigidBodyState& s) {
  return s.orientation.conjugate() * s.angular_momentum;
}

Vec3 angular_velocity(const RigidBodyState& s) {
  const Vec3& i = s.principal_inertia;
  // Isotropic (a sphere): w = L / I in any frame; skipping the two rotations saves their round-off.
  if (i[0] == i[1] && i[1] == i[2]) return s.angular_momentum / i[0];
  return s.orientation * body_angular_momentum(s).cwiseQuotient(s.principal_inertia);
}

double translational_kinetic_energy(const RigidBodyState& s) { return 0.5 * s.mass * s.velocity.squaredNorm(); }

double rotational_kinetic_energy(const RigidBodyState& s) {
  const Vec3 lb = body_angular_momentum(s);
  return 0.5 * lb.cwiseProduct(lb).cwiseQuotient(s.principal_inertia).sum();
}

double kinetic_energy(const RigidBodyState& s) {
  return translational_kinetic_energy(s) + rotational_kinetic_energy(s);
}

Vec3 angular_momentum_about_origin(const RigidBodyState& s) {
  return s.position.cross(s.mass * s.velocity) + s.angular_momentum;
}

void free_rotation(RigidBodyState& s, double dt) {
  Vec3 lb = body_angular_momentum(s);
  Eigen::Quaterniond q = s.orientation;
  const double h = 0.5 * dt;
  rotor_step(q, lb, s.principal_inertia, 2, h);
  rotor_step(q, lb, s.principal_inertia, 1, h);
  rotor_step(q, lb, s.principal_inertia, 0, dt);
  rotor_step(q, lb, s.principal_inertia, 1, h);
  rotor_step(q, lb, s.principal_inertia, 2, h);
  // Round-off makes |q| wander by ~1e-16 per step; renormalising keeps R orthogonal. L stays the
  // stored space-frame vector: the free rotor conserves it exactly.
  q.normalize();
  s.orientation = q;
}

void first_half(RigidBodyState& s, const Vec3& force, const Vec3& torque, double dt) {
  const double h = 0.5 * dt;
  // Same arithmetic as the World's sphere integrator (v += (h / m) F; x += dt v), so that a
  // one-sphere body follows a sphere bit for bit in translation.
  const double inv_m = 1.0 / s.mass;
  s.velocity += (h * inv_m) * force;
  s.angular_momentum += h * torque;
  s.position += dt * s.velocity;
  free_rotation(s, dt);
}

void second_half(RigidBodyState& s, const Vec3& force, const Vec3& torque, double dt) {
  const double h = 0.5 * dt;
  const double inv_m = 1.0 / s.mass;
  s.velocity += (h * inv_m) * force;
  s.angular_momentum += h * torque;
}

void sub_sphere_kinematics(const RigidBodyState& s, std::span<const Vec3> body_offsets, std::span<Vec3> centres,
                           std::span<Vec3> velocities) {
  if (centres.size() != body_offsets.size() || velocities.size() != body_offsets.size()) {
    std::ostringstream os;
    os << "sub_sphere_kinematics: " << body_offsets.size() << " offsets but " << centres.size() << " centres and "
       << velocities.size() << " velocities";
    throw std::invalid_argument(os.str());
  }
  const Eigen::Matrix3d r = rotation_matrix(s);
  const Vec3 w = angular_velocity(s);
  for (std::size_t n = 0; n < body_offsets.size(); ++n) {
    const Vec3 arm = r * body_offsets[n];
    centres[n] = s.position + arm;
    velocities[n] = s.velocity + w.cross(arm);
  }
}

Eigen::Isometry3d mesh_to_space(const RigidBodyState& s, const Vec3& mesh_centre_of_mass,
                                const Eigen::Quaterniond& body_to_mesh) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (s.orientation * body_to_mesh.conjugate()).toRotationMatrix();
  t.translation() = s.position - t.linear() * mesh_centre_of_mass;
  return t;
}

void add_sub_sphere_wrench(BodyWrench& w, const RigidBodyState& s, const Vec3& point, const Vec3& force,
                           const Vec3& couple) {
  w.force += force;
  w.torque += (point - s.position).cross(force) + couple;
}

}  // namespace admix::dem
