// SPDX-License-Identifier: MIT
// The closed triangle mesh record shared by every part of carrier shape work (generation,
// metrics, multisphere filling), and the one error type of the shapes part. Plain data, SI units
// once a carrier has been scaled (generation works on a unit sphere first).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace admix::dem::shapes {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Faces are vertex index triples, counter-clockwise seen from outside (outward normals).
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
};

// Bad input to the shapes part: an unrealisable spectrum, a mesh that is not closed or not
// star-shaped, an empty sphere set. The message names the quantity and the value.
class ShapeError : public std::invalid_argument {
 public:
  explicit ShapeError(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace admix::dem::shapes
