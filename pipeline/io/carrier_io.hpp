// SPDX-License-Identifier: MIT
// Reading carriers stored by `admix carriers` (layout in pipeline/commands/carriers_command.cpp):
// /carriers/names, /carriers/descriptor_names, /carriers/descriptors [n, k] and per carrier
// /carriers/<name>/{mesh, metrics, multisphere}. The scenes get plain records: the multisphere
// template the engine needs, the mesh (for the normalised peak size and for ParaView) and the
// descriptor row an impact record carries.
#pragma once

#include "dem_micro/scenes/impact.hpp"
#include "dem_micro/shapes/multisphere_template.hpp"
#include "dem_micro/shapes/triangle_mesh.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace admix::pipeline::io {

struct StoredCarrier {
  std::string name;
  int id = 0;                                  // index in the set (file order)
  dem::shapes::MultisphereTemplate body;       // offsets in the body frame, mass properties
  dem::shapes::TriangleMesh mesh;              // mesh frame, m
  double equivalent_diameter = 0.0;            // m
  std::vector<std::string> descriptor_names;   // the set's descriptor columns
  std::vector<double> descriptors;             // this carrier's row
};

// Names of the carriers in a set file, in id order. std::invalid_argument naming the file when
// it is not a carrier set.
std::vector<std::string> carrier_names(const std::filesystem::path& file);

// One carrier by name; std::invalid_argument naming the file and the carrier when it is absent
// (listing the names the file has) or has no multisphere body.
StoredCarrier read_carrier(const std::filesystem::path& file, const std::string& name);

// The mesh moved into the body frame (centre of mass at the origin, principal axes along x, y, z),
// the frame of the template's sub-sphere offsets: x_body = q^-1 (x_mesh - c).
dem::shapes::TriangleMesh body_frame_mesh(const StoredCarrier& carrier);

// The carrier's sub-spheres, site energies and mass properties, as the scenes take them.
dem::CarrierBody carrier_body(const StoredCarrier& carrier);

// The impact scene's target: carrier_body, the body-frame mesh, R_eq and the descriptor row.
dem::CarrierTarget impact_target(const StoredCarrier& carrier);

}  // namespace admix::pipeline::io
