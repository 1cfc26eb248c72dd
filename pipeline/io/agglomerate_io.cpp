// SPDX-License-Identifier: MIT
// HDF5 store of built agglomerates (layout in agglomerate_io.hpp).
#include "pipeline/io/agglomerate_io.hpp"

#include "pipeline/io/particle_snapshots.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace admix::pipeline::io {

namespace {

constexpr const char* kLayout = "admix agglomerate";

const char* const kPrimaryReals[] = {"radius",           "density",          "youngs_modulus", "poisson_ratio",
                                     "restitution",      "sliding_friction", "rolling_friction", "work_of_adhesion"};

double* primary_field(dem::Species& s, const std::string& name) {
  if (name == "radius") return &s.radius;
  if (name == "density") return &s.density;
  if (name == "youngs_modulus") return &s.material.youngs_modulus;
  if (name == "poisson_ratio") return &s.material.poisson_ratio;
  if (name == "restitution") return &s.material.restitution;
  if (name == "sliding_friction") return &s.material.sliding_friction;
  if (name == "rolling_friction") return &s.material.rolling_friction;
  return &s.work_of_adhesion;
}

}  // namespace

void write_agglomerate(H5Writer& w, const dem::Agglomerate& a, const std::string& group) {
  const std::size_t n = a.positions.size();
  std::vector<double> pos;
  pos.reserve(3 * n);
  for (const auto& x : a.positions) pos.insert(pos.end(), {x[0], x[1], x[2]});
  w.group(group);
  w.attribute(group, "layout", std::string(kLayout));
  w.attribute(group, "version", std::int64_t{kAgglomerateVersion});
  w.attribute(group, "placement", a.placement);
  w.attribute(group, "seed", static_cast<std::int64_t>(a.seed));
  w.attribute(group, "converged", std::int64_t{a.converged ? 1 : 0});
  w.attribute(group, "compaction_capped", std::int64_t{a.compaction_capped ? 1 : 0});
  w.write(group + "/position", pos, {n, 3});
  w.attribute(group + "/position", "unit", std::string("m"));
  w.write(group + "/radius", a.radii);
  w.attribute(group + "/radius", "unit", std::string("m"));
  dem::Species s = a.primary;
  for (const char* name : kPrimaryReals) w.write(group + "/primary/" + name, *primary_field(s, name));
  w.write(group + "/primary/name", a.primary.name);
  w.write(group + "/primary/contact_law", std::string(dem::contact_law_name(a.primary.contact_law)));
  w.write(group + "/n_particles", std::int64_t{a.n_particles});
  w.write(group + "/n_contacts", a.n_contacts);
  w.write(group + "/steps", a.steps);
  w.write(group + "/radius_of_gyration_m", a.radius_of_gyration_m);
  w.write(group + "/packing_fraction", a.packing_fraction);
  w.write(group + "/coordination_number", a.coordination_number);
  w.write(group + "/outer_radius_m", a.outer_radius_m);
  w.write(group + "/kinetic_energy_J", a.kinetic_energy_J);
  w.write(group + "/initial_radius_of_gyration_m", a.initial_radius_of_gyration_m);
  std::vector<std::int64_t> pairs;
  pairs.reserve(2 * a.contacts.size());
  for (const auto& c : a.contacts) pairs.insert(pairs.end(), {c.i, c.j});
  w.write(group + "/contacts", pairs, {a.contacts.size(), 2});
  w.attribute(group + "/contacts", "meaning", std::string("attached primary pairs (i, j), 0-based rows of position"));

  ParticleFrame f;
  f.step = a.steps;
  f.position = pos;
  f.velocity.assign(pos.size(), 0.0);
  f.radius = a.radii;
  f.species.assign(n, 0);
  for (std::size_t k = 0; k < n; ++k) f.id.push_back(static_cast<std::int64_t>(k));
  append_particle_frame(w, "agglomerate", f);
}

dem::Agglomerate read_agglomerate(const std::filesystem::path& file, const std::string& group) {
  const std::string where = fmt::format("agglomerate file '{}'", file.string());
  try {
    H5Reader r(file);
    if (!r.exists(group)) throw std::invalid_argument(fmt::format("{} has no group {}", where, group));
    if (!r.has_attribute(group, "layout") || r.attribute_string(group, "layout") != kLayout)
      throw std::invalid_argument(fmt::format("{}: group {} is not an admix agglomerate", where, group));
    const std::int64_t version = r.attribute_int(group, "version");
    if (version != 1 && version != kAgglomerateVersion)
      throw std::invalid_argument(
          fmt::format("{}: layout version {} (this admix reads versions 1 to {})", where, version, kAgglomerateVersion));
    dem::Agglomerate a;
    const std::vector<double> pos = r.read_doubles(group + "/position");
    a.radii = r.read_doubles(group + "/radius");
    if (pos.size() != 3 * a.radii.size() || a.radii.empty())
      throw std::invalid_argument(fmt::format("{}: {} position values for {} radii", where, pos.size(), a.radii.size()));
    for (std::size_t k = 0; k < a.radii.size(); ++k) a.positions.emplace_back(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]);
    for (const char* name : kPrimaryReals) {
      const auto v = r.read_doubles(group + "/primary/" + name);
      if (v.size() != 1) throw std::invalid_argument(fmt::format("{}: primary/{} is not a scalar", where, name));
      *primary_field(a.primary, name) = v.front();
    }
    a.primary.name = r.read_string(group + "/primary/name");
    // Files written before the law was stored were built with JKR, the only law then.
    if (r.exists(group + "/primary/contact_law")) {
      const std::string law = r.read_string(group + "/primary/contact_law");
      try {
        a.primary.contact_law = dem::contact_law_from_name(law);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(fmt::format("{}: primary/contact_law: {}", where, e.what()));
      }
    }
    a.placement = r.attribute_string(group, "placement");
    a.seed = static_cast<std::uint64_t>(r.attribute_int(group, "seed"));
    a.converged = r.attribute_int(group, "converged") != 0;
    a.steps = r.read_ints(group + "/steps").front();
    a.kinetic_energy_J = r.read_doubles(group + "/kinetic_energy_J").front();
    const std::int64_t n_contacts = r.read_ints(group + "/n_contacts").front();
    if (version >= 2) {
      a.compaction_capped = r.attribute_int(group, "compaction_capped") != 0;
      a.initial_radius_of_gyration_m = r.read_doubles(group + "/initial_radius_of_gyration_m").front();
      const std::vector<std::int64_t> pairs = r.read_ints(group + "/contacts");
      if (pairs.size() % 2 != 0 || static_cast<std::int64_t>(pairs.size() / 2) != n_contacts)
        throw std::invalid_argument(fmt::format("{}: {} contact values for n_contacts = {}", where, pairs.size(), n_contacts));
      const auto n = static_cast<std::int64_t>(a.radii.size());
      for (std::size_t k = 0; k < pairs.size(); k += 2) {
        if (pairs[k] < 0 || pairs[k + 1] < 0 || pairs[k] >= n || pairs[k + 1] >= n || pairs[k] == pairs[k + 1])
          throw std::invalid_argument(
              fmt::format("{}: contact row {} names ({}, {}), not a pair of its {} primaries", where, k / 2, pairs[k], pairs[k + 1], n));
        a.contacts.push_back({static_cast<int>(pairs[k]), static_cast<int>(pairs[k + 1])});
      }
    }
    // The structure is re-measured from the stored primaries (the stored contact count stays:
    // it needs the contact history, which positions alone cannot give).
    dem::measure_structure(a, n_contacts);
    return a;
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    throw std::invalid_argument(fmt::format("{} cannot be read: {}", where, e.what()));
  }
}

}  // namespace admix::pipeline::io
