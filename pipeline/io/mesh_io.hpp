// SPDX-License-Identifier: MIT
// Triangle-mesh files for carriers: binary STL (80-byte header, uint32 face count, per face the
// normal, three vertices as float32 and a uint16 attribute, little-endian) and ASCII OFF
// (Geomview: "OFF", counts, vertices, "3 i j k" faces). Both are read by ParaView, MeshLab and
// most CAD tools; OFF keeps the shared vertices, STL repeats them per face.
#pragma once

#include "dem_micro/shapes/triangle_mesh.hpp"

#include <filesystem>
#include <string>

namespace admix::pipeline::io {

// Throw std::runtime_error naming the file when it cannot be written.
void write_stl(const std::filesystem::path& file, const dem::shapes::TriangleMesh& mesh, const std::string& header);
void write_off(const std::filesystem::path& file, const dem::shapes::TriangleMesh& mesh);

}  // namespace admix::pipeline::io
