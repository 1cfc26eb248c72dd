// SPDX-License-Identifier: MIT
// Reader of stored carrier sets (layout in carrier_io.hpp).
#include "pipeline/io/carrier_io.hpp"

#include "pipeline/io/h5.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace admix::pipeline::io {
namespace {

std::string where(const std::filesystem::path& file) { return file.string(); }

std::vector<dem::shapes::Vec3> rows3(const std::vector<double>& flat, const std::string& what) {
  if (flat.size() % 3 != 0) throw std::invalid_argument(what + ": expected rows of 3 values");
  std::vector<dem::shapes::Vec3> out;
  for (std::size_t i = 0; i < flat.size(); i += 3) out.emplace_back(flat[i], flat[i + 1], flat[i + 2]);
  return out;
}

double scalar(const H5Reader& r, const std::string& path) {
  const std::vector<double> v = r.read_doubles(path);
  if (v.size() != 1) throw std::invalid_argument(fmt::format("{}: {} is not a scalar", where(r.path()), path));
  return v[0];
}

}  // namespace

std::vector<std::string> carrier_names(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw std::invalid_argument(fmt::format("{}: carrier set file not found", where(file)));
  const H5Reader r(file);
  if (!r.exists("/carriers/names"))
    throw std::invalid_argument(fmt::format("{}: not a carrier set (no /carriers/names; write one with `admix carriers`)",
                                            where(file)));
  return r.read_strings("/carriers/names");
}

StoredCarrier read_carrier(const std::filesystem::path& file, const std::string& name) {
  const std::vector<std::string> names = carrier_names(file);
  std::size_t id = names.size();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) id = i;
  }
  if (id == names.size()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument(fmt::format("{}: unknown carrier '{}' (the set has: {})", where(file), name, known));
  }
  const H5Reader r(file);
  const std::string g = "/carriers/" + name;
  const std::string bg = g + "/multisphere";
  if (!r.exists(bg + "/radii_m"))
    throw std::invalid_argument(fmt::format("{}: carrier '{}' has no multisphere body (multisphere.enabled = false?)",
                                            where(file), name));
  StoredCarrier c;
  c.name = name;
  c.id = static_cast<int>(id);
  const std::string what = fmt::format("{}: carrier '{}'", where(file), name);
  auto& t = c.body;
  t.offsets = rows3(r.read_doubles(bg + "/offsets_m"), what + " multisphere/offsets_m");
  t.radii = r.read_doubles(bg + "/radii_m");
  if (t.offsets.size() != t.radii.size() || t.radii.empty())
    throw std::invalid_argument(what + ": multisphere offsets and radii differ in length or are empty");
  t.mass = scalar(r, bg + "/mass_kg");
  t.volume = scalar(r, bg + "/volume_m3");
  t.density = scalar(r, bg + "/density_kg_m3");
  const std::vector<double> inertia = r.read_doubles(bg + "/principal_inertia_kg_m2");
  const std::vector<double> q = r.read_doubles(bg + "/orientation_wxyz");
  const std::vector<double> com = r.read_doubles(bg + "/centre_of_mass_m");
  if (inertia.size() != 3 || q.size() != 4 || com.size() != 3)
    throw std::invalid_argument(what + ": malformed multisphere mass properties");
  t.principal_inertia = dem::shapes::Vec3(inertia[0], inertia[1], inertia[2]);
  t.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  t.centre_of_mass = dem::shapes::Vec3(com[0], com[1], com[2]);
  const std::string ms = r.has_attribute(bg, "mass_source") ? r.attribute_string(bg, "mass_source") : "";
  t.mass_source = ms.rfind("mesh", 0) == 0 ? dem::shapes::MassSource::Mesh : dem::shapes::MassSource::UnionGrid;
  if (r.exists(bg + "/site_surface_energy_J_m2")) {
    t.site_surface_energy = r.read_doubles(bg + "/site_surface_energy_J_m2");
    t.site_energy_median = scalar(r, bg + "/site_energy_median_J_m2");
    t.site_energy_geometric_sd = scalar(r, bg + "/site_energy_geometric_sd");
    if (t.site_surface_energy.size() != t.radii.size())
      throw std::invalid_argument(what + ": site energies and sub-spheres differ in number");
  }
  c.mesh.vertices = rows3(r.read_doubles(g + "/mesh/vertices_m"), what + " mesh/vertices_m");
  const std::vector<std::int64_t> faces = r.read_ints(g + "/mesh/faces");
  if (faces.size() % 3 != 0) throw std::invalid_argument(what + ": mesh/faces must have 3 columns");
  for (std::size_t i = 0; i < faces.size(); i += 3) {
    c.mesh.faces.push_back({static_cast<int>(faces[i]), static_cast<int>(faces[i + 1]), static_cast<int>(faces[i + 2])});
  }
  c.equivalent_diameter = scalar(r, g + "/metrics/equivalent_diameter_m");
  if (r.exists("/carriers/descriptors")) {
    c.descriptor_names = r.read_strings("/carriers/descriptor_names");
    const std::vector<double> table = r.read_doubles("/carriers/descriptors");
    const std::size_t k = c.descriptor_names.size();
    if (k == 0 || table.size() != k * names.size()) throw std::invalid_argument(what + ": malformed /carriers/descriptors");
    c.descriptors.assign(table.begin() + static_cast<std::ptrdiff_t>(id * k),
                         table.begin() + static_cast<std::ptrdiff_t>((id + 1) * k));
  }
  return c;
}

dem::shapes::TriangleMesh body_frame_mesh(const StoredCarrier& carrier) {
  const Eigen::Matrix3d to_body = carrier.body.orientation.conjugate().toRotationMatrix();
  dem::shapes::TriangleMesh m;
  m.faces = carrier.mesh.faces;
  m.vertices.reserve(carrier.mesh.vertices.size());
  for (const auto& v : carrier.mesh.vertices) m.vertices.push_back(to_body * (v - carrier.body.centre_of_mass));
  return m;
}

dem::CarrierBody carrier_body(const StoredCarrier& carrier) {
  dem::CarrierBody c;
  c.name = carrier.name;
  c.offsets = carrier.body.offsets;
  c.radii = carrier.body.radii;
  c.site_work_of_adhesion = carrier.body.site_surface_energy;
  c.site_energy_median = carrier.body.site_energy_median;
  c.site_energy_geometric_sd = carrier.body.site_energy_geometric_sd;
  c.mass = carrier.body.mass;
  c.principal_inertia = carrier.body.principal_inertia;
  return c;
}

dem::CarrierTarget impact_target(const StoredCarrier& carrier) {
  dem::CarrierTarget t;
  static_cast<dem::CarrierBody&>(t) = carrier_body(carrier);
  t.id = carrier.id;
  t.mesh = body_frame_mesh(carrier);
  t.equivalent_radius = 0.5 * carrier.equivalent_diameter;
  t.descriptor_names = carrier.descriptor_names;
  t.descriptors = carrier.descriptors;
  return t;
}

}  // namespace admix::pipeline::io
