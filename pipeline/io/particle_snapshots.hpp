// SPDX-License-Identifier: MIT
// Particle snapshots in the H5MD 1.1 layout (de Buyl, Colberg and Hoefling 2014, Comput. Phys.
// Commun. 185:1546):
//   /particles/<group>/box                           dimension = 3, boundary = [none, none, none]
//   /particles/<group>/position/{step,time,value}    step [frames], time [frames] (s), value [frames, N, 3] (m)
//   /particles/<group>/velocity/{step,time,value}    value [frames, N, 3] (m s-1)
//   /particles/<group>/radius (m), species, id       time-independent [N]
// and their export to ParaView (.vtp per frame plus a .pvd time index), since ParaView does not
// read H5MD.
#pragma once

#include "pipeline/io/h5.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace admix::pipeline::io {

struct ParticleFrame {
  std::int64_t step = 0;
  double time = 0.0;
  std::vector<double> position;  // 3N, x y z per particle, m
  std::vector<double> velocity;  // 3N, m/s (may be empty)
  std::vector<double> radius;    // N, m (written with the first frame)
  std::vector<std::int64_t> species;  // N
  std::vector<std::int64_t> id;       // N
};

// The step, time, positions and velocities of a frame from a scene's snapshot (a type with step,
// time and position / velocity sequences of 3-vectors); radius, species and id are the caller's.
template <class Snapshot>
ParticleFrame motion_frame(const Snapshot& s) {
  ParticleFrame f;
  f.step = s.step;
  f.time = s.time;
  f.position.reserve(3 * s.position.size());
  f.velocity.reserve(3 * s.velocity.size());
  for (const auto& x : s.position) f.position.insert(f.position.end(), {x[0], x[1], x[2]});
  for (const auto& v : s.velocity) f.velocity.insert(f.velocity.end(), {v[0], v[1], v[2]});
  return f;
}

// Appends a frame; the first frame of a group also writes radius, species and id.
void append_particle_frame(H5Writer& w, const std::string& group, const ParticleFrame& f);

// Reads every frame of a group back.
std::vector<ParticleFrame> read_particle_frames(const H5Reader& r, const std::string& group);

// A triangle mesh stored as <path>/vertices [V,3] and <path>/triangles [F,3].
struct MeshData {
  std::string name;  // the path with '/' -> '_', without the leading '/'
  std::string path;  // e.g. /carriers/<carrier>
  std::vector<double> vertices;
  std::vector<std::int64_t> triangles;
};

struct VtkExport {
  std::vector<std::filesystem::path> files;  // every file written, .pvd first
  int frames = 0;
  int meshes = 0;
};

// Writes <out_dir>/<stem>_<group>_<frame>.vtp for every particle group and frame, carrier meshes
// found anywhere under /carriers (groups holding `vertices` and `triangles`, or `vertices_m` and
// `faces` as in a carrier set of `admix carriers`) as <stem>_<mesh>.vtp,
// and one <stem>.pvd indexing all of them by time. A particle group that names its carrier
// (/particles/<group>/carrier, as impact results do) gets that carrier's mesh, posed as stored,
// indexed at each of its frame times, so the static carrier shows at every frame; meshes that no
// group names are then written but left out of the index (they would all overlap at the origin).
// Without such links every mesh is indexed once, at time 0. A mixer result's walls
// (/mix/walls/<k>/{vertices, triangles} at rest, /mix/wall_motion per frame) are written posed at
// every frame of /particles/mix as <stem>_wall_<name>_<frame>.vtp, one part per wall; its
// multisphere carriers' surfaces (/mix/carrier_meshes, /mix/body_shape, /mix/body_pose) posed
// at every frame as <stem>_carriers_<frame>.vtp.
VtkExport export_vtk(const std::filesystem::path& h5_file, const std::filesystem::path& out_dir);

}  // namespace admix::pipeline::io
