// SPDX-License-Identifier: MIT
// The HDF5 writers of `admix dispersion` (dispersion_output.hpp).
#include "pipeline/commands/dispersion_output.hpp"

#include "pipeline/io/particle_snapshots.hpp"

#include <fmt/format.h>

namespace admix::pipeline::dispersion_output {
namespace {

void write_distribution(io::H5Writer& w, const std::string& g, const dem::ForceDistribution& f, const std::string& what) {
  w.write(g + "/values_N", f.values);
  w.attribute(g + "/values_N", "meaning", what);
  w.write(g + "/median_N", f.median);
  w.write(g + "/geometric_mean_N", f.geometric_mean);
  w.write(g + "/geometric_sd", f.geometric_sd);
  w.attribute(g + "/geometric_sd", "definition", std::string("exp(sample sd of ln F)"));
  w.write(g + "/min_N", f.min);
  w.write(g + "/max_N", f.max);
  w.write(g + "/bin_edges_N", f.bin_edges);
  w.write(g + "/counts", f.counts);
  w.attribute(g + "/counts", "meaning", std::string("values per bin; bins equal in ln F between min and max"));
}

void write_metrics(io::H5Writer& w, const std::string& g, const dem::UnitMetrics& m, const dem::DispersionDef& d) {
  const auto pb = static_cast<std::size_t>(d.polar_bins);
  const auto ab = static_cast<std::size_t>(d.azimuth_bins);
  w.write(g + "/n_attached", static_cast<std::int64_t>(m.n_attached));
  w.write(g + "/n_detached", static_cast<std::int64_t>(m.n_detached));
  w.write(g + "/carrier_drug_contacts", m.carrier_drug_contacts);
  w.write(g + "/drug_drug_contacts", m.drug_drug_contacts);
  w.write(g + "/contact_points", std::vector<std::int64_t>(m.contact_points.begin(), m.contact_points.end()));
  w.attribute(g + "/contact_points", "meaning",
              std::string("attached drug with 0 (held through other drug), 1, 2, 3+ contacts with the carrier (a drug "
                          "touching two sub-spheres of a body has 2)"));
  w.write(g + "/drug_histogram", m.drug_histogram, {pb, ab});
  w.attribute(g + "/drug_histogram", "meaning",
              std::string("attached drug per bin [polar, azimuth] in the carrier frame (body frame of a multisphere "
                          "carrier, aligned with the world at impact; world axes for a sphere); polar angle of the drug "
                          "centre from the frame's -z (the impact direction) uniform in [0, pi], azimuth from +x "
                          "uniform in [0, 2 pi)"));
  w.write(g + "/force_histogram", m.force_histogram, {pb, ab});
  w.attribute(g + "/force_histogram", "meaning",
              std::string("sum of the carrier-contact pull-off forces 1.5 pi Gamma R* of the attached drug per bin"));
  w.attribute(g + "/force_histogram", "unit", std::string("N"));
  w.write(g + "/layers", m.layers);
  w.attribute(g + "/layers", "meaning",
              std::string("attached drug per layer 1, 2, ...: layer i holds a drug whose centre is within (2i - 1) "
                          "r_drug of the carrier surface (distance to the sphere union for a body)"));
  w.write(g + "/coated", static_cast<std::int64_t>(m.coated ? 1 : 0));
  write_distribution(w, g + "/contact_force", m.contact_force,
                     "F_C = 1.5 pi Gamma R* of every carrier contact of an attached drug, own R* and site Gamma");
  write_distribution(w, g + "/drug_force", m.drug_force,
                     "per attached drug with carrier contacts: the sum of F_C over its carrier contacts");
  w.write(g + "/contact_force/r_star_m", m.contact_r_star);
  w.write(g + "/contact_force/gamma_J_m2", m.contact_gamma);
  w.write(g + "/contact_force/site", m.contact_site);
  w.attribute(g + "/contact_force/site", "meaning", std::string("carrier sub-sphere of the contact (0-based)"));
}

void append_frame(io::H5Writer& w, const std::string& group, const dem::ParticleState& s, const dem::DispersionDef& d) {
  io::ParticleFrame f = io::motion_frame(s);
  for (std::size_t k = 0; k < s.position.size(); ++k) {
    const int id = static_cast<int>(k);
    const bool is_drug = id < d.n_drug;
    f.radius.push_back(is_drug ? d.drug.radius : (d.body ? d.body->radii[k - static_cast<std::size_t>(d.n_drug)]
                                                         : d.carrier.radius));
    f.species.push_back(is_drug ? 0 : 1);
    f.id.push_back(static_cast<std::int64_t>(k));
  }
  io::append_particle_frame(w, group, f);
}

std::vector<double> xyz(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void write_site_check(io::H5Writer& w, const std::string& g, const dem::SiteEnergyCheck& c) {
  w.write(g + "/input_median_J_m2", c.input_median);
  w.write(g + "/input_geometric_sd", c.input_geometric_sd);
  w.write(g + "/sites_median_J_m2", c.sites.median);
  w.write(g + "/sites_geometric_sd", c.sites.geometric_sd);
  w.write(g + "/contacted_sites_median_J_m2", c.contacted.median);
  w.write(g + "/contacted_sites_geometric_sd", c.contacted.geometric_sd);
  w.write(g + "/distinct_sites_touched", static_cast<std::int64_t>(c.distinct_sites));
  w.write(g + "/r_star_median_m", c.r_star.median);
  w.write(g + "/r_star_geometric_sd", c.r_star.geometric_sd);
  w.write(g + "/predicted_force_median_N", c.predicted_median_N);
  w.write(g + "/predicted_force_geometric_sd", c.predicted_geometric_sd);
  w.write(g + "/measured_force_median_N", c.measured_median_N);
  w.write(g + "/measured_force_geometric_sd", c.measured_geometric_sd);
  w.attribute(g + "/predicted_force_geometric_sd", "definition",
              std::string("exp(sqrt(ln^2(input gsd) / 4 + var ln R*)): F_C = 1.5 pi Gamma_cd sqrt(Gamma_site / "
                          "Gamma_cc) R*, site and R* independent"));
}

}  // namespace

// Writes one carrier's unit and runs under g; returns its text table.
std::string write_carrier(io::H5Writer& w, const std::string& g, const std::string& frames_prefix,
                          const dem::DispersionResult& r, const dem::DispersionDef& def) {
  const std::string u = g + "/unit";
  std::vector<double> xs;
  for (const auto& x : r.unit.drug_positions) xs.insert(xs.end(), {x[0], x[1], x[2]});
  w.write(u + "/drug_positions", xs, {r.unit.drug_positions.size(), 3});
  w.write(u + "/build_steps", r.unit.steps);
  w.write(u + "/build_s", r.unit.build_wall_s);
  w.write(u + "/kinetic_energy_J", r.unit.kinetic_energy_J);
  w.write(u + "/ke_limit_J", r.unit.ke_limit_J);
  w.write(u + "/adhesion_energy_J", r.unit.adhesion.total_J);
  w.write(u + "/adhesion_energy_carrier_drug_J", r.unit.adhesion.carrier_drug_J);
  w.write(u + "/adhesion_energy_drug_drug_J", r.unit.adhesion.drug_drug_J);
  w.attribute(u + "/adhesion_energy_J", "meaning",
              std::string("sum over touching carrier-drug and drug-drug contacts of the JKR work of separation from "
                          "the zero-load point to pull-off, each with its own R* (and site Gamma): "
                          "-jkr_energy(delta(a0))"));
  w.write(u + "/carrier_mass_kg", r.unit.carrier_mass_kg);
  w.write(u + "/drug_mass_kg", r.unit.drug_mass_kg);
  w.write(u + "/bounding_radius_m", r.unit.bounding_radius_m);
  w.write(u + "/dt_s", r.dt);
  w.write(u + "/wall_z_m", r.wall_z_m);
  write_metrics(w, u + "/before", r.unit.metrics, def);
  if (r.unit.site_energy) write_site_check(w, u + "/site_energy", *r.unit.site_energy);
  if (def.body) {
    w.write(u + "/sub_sphere_count", static_cast<std::int64_t>(def.body->radii.size()));
    if (!def.body->site_work_of_adhesion.empty())
      w.write(u + "/site_work_of_adhesion_J_m2", def.body->site_work_of_adhesion);
  }

  std::string table =
      "  speed m/s  eta         dispersion  attached  crushed  contacts 0/1/2/3+  steps   rebound m/s  spin rad/s  wall s\n";
  for (const dem::DispersionRun& run : r.runs) {
    const std::string name = fmt::format("{:.6g}", run.speed_m_s);
    const std::string rg = g + "/" + name;
    w.write(rg + "/speed_m_s", run.speed_m_s);
    w.write(rg + "/impact_energy_J", run.impact_energy_J);
    w.write(rg + "/dispersion_ratio", run.dispersion_ratio);
    w.write(rg + "/energy_ratio", run.energy_ratio);
    w.write(rg + "/n_crushed", static_cast<std::int64_t>(run.n_crushed));
    w.write(rg + "/rebounded", static_cast<std::int64_t>(run.rebounded ? 1 : 0));
    w.write(rg + "/settled", static_cast<std::int64_t>(run.settled ? 1 : 0));
    w.write(rg + "/carrier_rebound_velocity_m_s", run.carrier_rebound_velocity_m_s);
    w.write(rg + "/carrier_omega_after_rad_s", xyz(run.carrier_omega_after));
    w.write(rg + "/momentum_before_kg_m_s", xyz(run.momentum_before));
    const Eigen::Quaterniond& q = run.state_after.carrier_orientation;
    w.write(rg + "/carrier_orientation_after_wxyz", std::vector<double>{q.w(), q.x(), q.y(), q.z()});
    w.attribute(rg + "/carrier_orientation_after_wxyz", "meaning",
                std::string("body -> world rotation of the carrier at the end (identity at impact; sphere: not tracked)"));
    w.write(rg + "/carrier_position_after_m", xyz(run.state_after.carrier_position));
    w.write(rg + "/max_overlap_m", run.max_overlap_m);
    w.write(rg + "/steps", run.steps);
    w.write(rg + "/wall_s", run.wall_s);
    write_metrics(w, rg + "/before", r.unit.metrics, def);
    write_metrics(w, rg + "/after", run.after, def);
    const std::string frames = frames_prefix + "v_" + name;
    append_frame(w, frames, run.state_before, def);
    append_frame(w, frames, run.state_after, def);
    const auto& cp = run.after.contact_points;
    table += fmt::format("  {:<9.4g}  {:<10.4g}  {:<10.4f}  {:<8d}  {:<7d}  {:<18}  {:<7d} {:<12.3g} {:<11.3g} {:.1f}{}\n",
                         run.speed_m_s, run.energy_ratio, run.dispersion_ratio, run.after.n_attached, run.n_crushed,
                         fmt::format("{}/{}/{}/{}", cp[0], cp[1], cp[2], cp[3]), run.steps,
                         run.carrier_rebound_velocity_m_s, run.carrier_omega_after.norm(), run.wall_s,
                         run.settled ? "" : " (NOT settled: impact_max_steps reached)");
  }
  const auto& cp = r.unit.metrics.contact_points;
  const auto& m = r.unit.metrics;
  std::string head = fmt::format(
      "  unit: {} drug, bounding radius {:.4g} um, built in {} steps ({:.1f} s; kinetic energy {:.3g} J < {:.3g} J), "
      "contacts carrier-drug {} drug-drug {}, contact points 0/1/2/3+ {}/{}/{}/{}, layers {}, adhesion energy {:.4g} J\n"
      "  F_C per contact: median {:.4g} N, gsd {:.4g}; per drug: median {:.4g} N, gsd {:.4g}\n",
      def.n_drug, r.unit.bounding_radius_m * 1e6, r.unit.steps, r.unit.build_wall_s, r.unit.kinetic_energy_J,
      r.unit.ke_limit_J, m.carrier_drug_contacts, m.drug_drug_contacts, cp[0], cp[1], cp[2], cp[3], m.layers.size(),
      r.unit.adhesion.total_J, m.contact_force.median, m.contact_force.geometric_sd, m.drug_force.median,
      m.drug_force.geometric_sd);
  if (r.unit.site_energy) {
    const auto& c = *r.unit.site_energy;
    head += fmt::format(
        "  site Gamma: input median {:.4g} J/m^2 gsd {:.4g}; drawn gsd {:.4g}; at contacts gsd {:.4g} ({} sites); "
        "R* gsd {:.4g}; F_C predicted median {:.4g} N gsd {:.4g}, measured {:.4g} N gsd {:.4g}\n",
        c.input_median, c.input_geometric_sd, c.sites.geometric_sd, c.contacted.geometric_sd, c.distinct_sites,
        c.r_star.geometric_sd, c.predicted_median_N, c.predicted_geometric_sd, c.measured_median_N,
        c.measured_geometric_sd);
  }
  return head + table;
}

void write_units(io::H5Writer& w, const dem::UnitDispersionResult& r, const dem::UnitDispersionDef& def) {
  const std::string g = "/dispersion/units";
  const std::size_t nu = r.units.size(), ns = def.impact.speeds.size();
  const std::vector<std::size_t> dims{nu, ns};
  std::vector<std::int64_t> carrier, n_drug, n_fines, direct, contacts, cut;
  std::vector<double> m_c, m_d, m_f, adhesion, wall_z, rotation;
  std::vector<double> fpf, eta, rebound, overlap, wall_s;
  std::vector<std::int64_t> det_d, det_f, crushed, settled, rebounded, steps;
  for (const dem::UnitOutcome& u : r.units) {
    carrier.push_back(u.carrier);
    n_drug.push_back(u.n_drug);
    n_fines.push_back(u.n_fines);
    direct.push_back(u.direct_drug);
    contacts.push_back(u.n_contacts);
    cut.push_back(u.cut_contacts);
    m_c.push_back(u.carrier_mass_kg);
    m_d.push_back(u.drug_mass_kg);
    m_f.push_back(u.fines_mass_kg);
    adhesion.push_back(u.adhesion_energy_J);
    wall_z.push_back(u.wall_z_m);
    rotation.insert(rotation.end(), {u.rotation.w(), u.rotation.x(), u.rotation.y(), u.rotation.z()});
    for (const dem::UnitRun& run : u.runs) {
      fpf.push_back(run.fpf);
      eta.push_back(run.energy_ratio);
      det_d.push_back(run.drug_detached);
      det_f.push_back(run.fines_detached);
      crushed.push_back(run.n_crushed);
      settled.push_back(run.settled ? 1 : 0);
      rebounded.push_back(run.rebounded ? 1 : 0);
      steps.push_back(run.steps);
      rebound.push_back(run.carrier_rebound_velocity_m_s);
      overlap.push_back(run.max_overlap_m);
      wall_s.push_back(run.wall_s);
    }
  }
  w.write(g + "/speeds_m_s", def.impact.speeds);
  w.write(g + "/carrier", carrier);
  w.attribute(g + "/carrier", "meaning", std::string("carrier index in the mixer result of each unit (row)"));
  w.write(g + "/n_drug", n_drug);
  w.write(g + "/n_fines", n_fines);
  w.write(g + "/direct_drug", direct);
  w.attribute(g + "/direct_drug", "meaning", std::string("drug of the unit touching its carrier (the rest is held "
                                                         "through other drug or fines)"));
  w.write(g + "/n_contacts", contacts);
  w.write(g + "/cut_contacts", cut);
  w.attribute(g + "/cut_contacts", "meaning",
              std::string("contacts of the unit's drug and fines with other carriers in the blend, cut (bridges)"));
  w.write(g + "/carrier_mass_kg", m_c);
  w.write(g + "/drug_mass_kg", m_d);
  w.write(g + "/fines_mass_kg", m_f);
  w.write(g + "/adhesion_energy_J", adhesion);
  w.write(g + "/wall_z_m", wall_z);
  w.write(g + "/rotation_wxyz", rotation, {nu, 4});
  w.attribute(g + "/rotation_wxyz", "meaning",
              std::string("rotation applied to the unit as it lay in the blend, about its carrier centre"));
  w.write(g + "/fpf", fpf, dims);
  w.attribute(g + "/fpf", "meaning", std::string("[unit, speed]: detached drug mass / drug mass of the unit"));
  w.write(g + "/energy_ratio", eta, dims);
  w.write(g + "/drug_detached", det_d, dims);
  w.write(g + "/fines_detached", det_f, dims);
  w.write(g + "/n_crushed", crushed, dims);
  w.write(g + "/settled", settled, dims);
  w.write(g + "/rebounded", rebounded, dims);
  w.write(g + "/steps", steps, dims);
  w.write(g + "/carrier_rebound_velocity_m_s", rebound, dims);
  w.write(g + "/max_overlap_m", overlap, dims);
  w.write(g + "/wall_s", wall_s, dims);
  const dem::FpfSummary& f = r.summary;
  const std::string fg = "/dispersion/fpf";
  w.write(fg + "/speeds_m_s", def.impact.speeds);
  w.write(fg + "/fpf", f.fpf);
  w.attribute(fg + "/fpf", "meaning",
              std::string("per speed: detached drug mass over all units / drug mass over all units"));
  w.write(fg + "/fpf_low", f.fpf_low);
  w.write(fg + "/fpf_high", f.fpf_high);
  w.attribute(fg + "/fpf_low", "meaning",
              std::string("percentile bootstrap interval of the pooled FPF, units resampled with replacement"));
  w.write(fg + "/confidence", def.confidence);
  w.write(fg + "/bootstrap_samples", static_cast<std::int64_t>(def.bootstrap_samples));
  w.write(fg + "/fpf_unit_mean", f.fpf_unit_mean);
  w.write(fg + "/fines_detached_fraction", f.fines_detached);
  w.attribute(fg + "/fines_detached_fraction", "meaning",
              std::string("per speed: detached fines mass over all units / fines mass over all units"));
  w.write(fg + "/n_units", static_cast<std::int64_t>(nu));
  // The [carrier, speed] tables `admix plot dispersion` reads, one row per unit.
  std::vector<std::string> names;
  for (const dem::UnitOutcome& u : r.units) names.push_back("unit_" + std::to_string(u.carrier));
  w.write("/dispersion/summary/carrier_names", names);
  w.write("/dispersion/summary/speeds_m_s", def.impact.speeds);
  w.write("/dispersion/summary/dispersion_ratio", fpf, dims);
  w.write("/dispersion/summary/energy_ratio", eta, dims);
  w.attribute("/dispersion/summary/dispersion_ratio", "layout", std::string("[unit, speed]"));
  for (std::size_t k = 0; k < nu; ++k) {
    const dem::UnitOutcome& u = r.units[k];
    for (const dem::UnitRun& run : u.runs) {
      const std::string frames = fmt::format("{}_v_{:.6g}", names[k], run.speed_m_s);
      for (const dem::ParticleState* st : {&run.state_before, &run.state_after}) {
        io::ParticleFrame pf;
        pf.step = st->step;
        pf.time = st->time;
        for (std::size_t p = 0; p < st->position.size(); ++p) {
          pf.position.insert(pf.position.end(), {st->position[p].x(), st->position[p].y(), st->position[p].z()});
          pf.velocity.insert(pf.velocity.end(), {st->velocity[p].x(), st->velocity[p].y(), st->velocity[p].z()});
          pf.radius.push_back(u.radius[p]);
          pf.species.push_back(u.role[p]);
          pf.id.push_back(static_cast<std::int64_t>(p));
        }
        io::append_particle_frame(w, frames, pf);
      }
    }
  }
}

}  // namespace admix::pipeline::dispersion_output
