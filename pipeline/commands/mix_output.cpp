// SPDX-License-Identifier: MIT
// The frames and walls of an `admix mix` result (mix_output.hpp).
#include "pipeline/commands/mix_output.hpp"

#include "pipeline/io/particle_snapshots.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace admix::pipeline::mix_output {
namespace {

// A triangle mesh of wall `wd` where it is defined (t = 0 of the drive), for ParaView: a finite
// cylinder as 96 segments, an annular plate as a ring, a plane of the vibrating cell as its face
// of the cell [0, size]. export-vtk poses it at every frame from /mix/wall_motion.
void wall_mesh(const dem::WallDef& wd, const Eigen::Vector3d& box, std::vector<double>& v, std::vector<std::int64_t>& t) {
  const Eigen::Vector3d d = wd.direction.normalized();
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  const int n = 96;
  auto ring = [&](double r, double s) {
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * std::numbers::pi * k / n;
      const Eigen::Vector3d x = wd.point + s * d + r * (std::cos(a) * e1 + std::sin(a) * e2);
      v.insert(v.end(), {x.x(), x.y(), x.z()});
    }
  };
  auto band = [&](std::int64_t b0, std::int64_t b1) {
    for (int k = 0; k < n; ++k) {
      const std::int64_t a0 = b0 + k, a1 = b0 + (k + 1) % n, c0 = b1 + k, c1 = b1 + (k + 1) % n;
      t.insert(t.end(), {a0, a1, c1, a0, c1, c0});
    }
  };
  if (wd.kind != dem::WallKind::Plane) {
    ring(wd.radius, wd.axial_min);
    ring(wd.radius, wd.axial_max);
    band(0, n);
    return;
  }
  if (std::isfinite(wd.outer_radius)) {
    ring(std::max(wd.inner_radius, 1e-12), 0.0);
    ring(wd.outer_radius, 0.0);
    band(0, n);
    return;
  }
  // A face of the cell: the plane through `point` with normal along one axis, spanning the box.
  int axis = 0;
  d.cwiseAbs().maxCoeff(&axis);
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector3d x = wd.point;
    x[a] = (k == 1 || k == 2) ? box[a] : 0.0;
    x[b] = (k >= 2) ? box[b] : 0.0;
    v.insert(v.end(), {x.x(), x.y(), x.z()});
  }
  t.insert(t.end(), {0, 1, 2, 0, 2, 3});
}

}  // namespace

void write_frames(io::H5Writer& w, const dem::MixerResult& r) {
  const auto& L = r.layout;
  for (const dem::MixerFrame& f : r.frames) {
    io::ParticleFrame pf;
    pf.step = f.step;
    pf.time = f.time;
    for (std::size_t k = 0; k < f.position.size(); ++k) {
      pf.position.insert(pf.position.end(), {f.position[k].x(), f.position[k].y(), f.position[k].z()});
      pf.velocity.insert(pf.velocity.end(), {f.velocity[k].x(), f.velocity[k].y(), f.velocity[k].z()});
      pf.radius.push_back(L.radius[k]);
      pf.species.push_back(L.role[k]);
      pf.id.push_back(static_cast<std::int64_t>(k));
    }
    io::append_particle_frame(w, "mix", pf);
    std::vector<double> poses;
    for (std::size_t b = 0; b < f.body_position.size(); ++b) {
      const auto& x = f.body_position[b];
      const auto& q = f.body_orientation[b];
      poses.insert(poses.end(), {x.x(), x.y(), x.z(), q.w(), q.x(), q.y(), q.z()});
    }
    if (!poses.empty()) w.append("/mix/body_pose", poses, {f.body_position.size(), 7});
    std::vector<double> walls;
    for (std::size_t k = 0; k < f.wall_angle.size(); ++k)
      walls.insert(walls.end(), {f.wall_angle[k], f.wall_shift[k].x(), f.wall_shift[k].y(), f.wall_shift[k].z()});
    w.append("/mix/wall_motion", walls, {f.wall_angle.size(), 4});
  }
  w.attribute("/mix/wall_motion", "meaning",
              std::string("per frame and wall: rotation angle about the wall's rotation axis (rad), then the "
                          "translation of its rotation centre (m); frames as /particles/mix"));
  if (!r.frames.empty() && !r.frames.front().body_position.empty())
    w.attribute("/mix/body_pose", "meaning",
                std::string("per frame and carrier body: centre of mass x y z (m), orientation w x y z (body -> world)"));
}

void write_walls(io::H5Writer& w, const std::vector<dem::WallDef>& walls, const Eigen::Vector3d& box) {
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const dem::WallDef& wd = walls[k];
    const std::string g = "/mix/walls/" + std::to_string(k);
    std::vector<double> vertices;
    std::vector<std::int64_t> triangles;
    wall_mesh(wd, box, vertices, triangles);
    w.write(g + "/vertices", vertices, {vertices.size() / 3, 3});
    w.attribute(g + "/vertices", "unit", std::string("m"));
    w.write(g + "/triangles", triangles, {triangles.size() / 3, 3});
    w.write(g + "/rotation_centre_m", std::vector<double>{wd.motion.rotation_centre.x(), wd.motion.rotation_centre.y(),
                                                          wd.motion.rotation_centre.z()});
    w.write(g + "/name", wd.name);
    w.write(g + "/kind", std::string(wd.kind == dem::WallKind::Plane ? "plane"
                                     : wd.kind == dem::WallKind::CylinderInside ? "cylinder_inside"
                                                                                : "cylinder_outside"));
    w.write(g + "/point_m", std::vector<double>{wd.point.x(), wd.point.y(), wd.point.z()});
    w.write(g + "/direction", std::vector<double>{wd.direction.x(), wd.direction.y(), wd.direction.z()});
    w.write(g + "/radius_m", wd.radius);
    w.write(g + "/axial_extent_m", std::vector<double>{wd.axial_min, wd.axial_max});
    w.write(g + "/annulus_m", std::vector<double>{wd.inner_radius, wd.outer_radius});
    const auto& m = wd.motion;
    w.write(g + "/angular_velocity_rad_s", m.angular_velocity);
    w.write(g + "/rotation_axis", std::vector<double>{m.rotation_axis.x(), m.rotation_axis.y(), m.rotation_axis.z()});
    w.write(g + "/amplitude_m", std::vector<double>{m.amplitude.x(), m.amplitude.y(), m.amplitude.z()});
    w.write(g + "/frequency_hz", std::vector<double>{m.frequency.x(), m.frequency.y(), m.frequency.z()});
    w.write(g + "/start_time_s", m.start_time);
    w.write(g + "/spin_up_time_s", m.spin_up_time);
  }
}

}  // namespace admix::pipeline::mix_output
