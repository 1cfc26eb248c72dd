// SPDX-License-Identifier: MIT
// Metrics of an adhesive unit (docs/methods/scenes_and_metrics.md#dispersion-test, §6): attachment through the
// contact graph, carrier contact points per drug, drug layers by the distance to the carrier
// surface, spherical histograms of attached drug and adhesion force in the carrier's frame, the
// distribution of the pull-off force F_C = 1.5 pi Gamma R* per carrier contact and per drug, and
// the JKR work of separation of every contact.
//
// In a dispersion world the drug are particles 0 .. n_drug-1 and every later particle belongs to
// the carrier (one sphere, or the sub-spheres of one rigid body), so "a contact with the carrier"
// is a contact with any id >= n_drug; a drug touching two or three sub-spheres has two or three.
#pragma once

#include "dem_micro/dem.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace admix::dem {

// A positive sample (forces, N) summarised on a log scale: AFM adhesion forces on lactose are
// log-normal, so the median and the geometric standard deviation exp(sd ln F) are the natural
// pair, and the histogram has n_bins bins equal in ln F between the smallest and largest value.
struct ForceDistribution {
  std::vector<double> values;  // in contact (or drug) order
  double median = 0.0;
  double geometric_mean = 0.0;
  double geometric_sd = 1.0;
  double min = 0.0;
  double max = 0.0;
  std::vector<double> bin_edges;  // n_bins + 1 (empty for no values)
  std::vector<double> counts;     // n_bins
};
// Values must be > 0; n_bins >= 1.
ForceDistribution force_distribution(std::vector<double> values, int n_bins);

// Median and geometric sd of any positive sample (the helper of force_distribution).
struct LogStats {
  double median = 0.0;
  double geometric_sd = 1.0;
  double mean_log = 0.0;
  double var_log = 0.0;
};
LogStats log_stats(std::span<const double> values);

// The carrier's frame for the histograms: the centre (of mass) and the rotation from the world
// into the frame (body frame for a rigid body; identity for a sphere, whose orientation is not
// tracked). The polar angle is measured from the frame's -z axis, the impact direction at the
// moment of impact (the unit is built with the body frame aligned with the world).
struct CarrierFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d to_frame = Eigen::Matrix3d::Identity();
};

struct UnitMetricsOptions {
  int polar_bins = 6;     // polar angle theta in [0, pi] from the frame's -z, uniform in theta
  int azimuth_bins = 12;  // azimuth phi in [0, 2 pi) about it, from the frame's +x
  int force_bins = 20;    // bins of the F_C distributions
};

// The metrics of a unit at one moment.
struct UnitMetrics {
  int n_attached = 0;  // drug connected to the carrier through the contact graph
  int n_detached = 0;  // n_drug - n_attached (crushed and removed drug included)
  std::int64_t carrier_drug_contacts = 0;
  std::int64_t drug_drug_contacts = 0;
  // Attached drug with 0 (held only through other drug), 1, 2 and 3+ contacts with the carrier.
  std::array<int, 4> contact_points{0, 0, 0, 0};
  // [polar_bins x azimuth_bins], polar-major, by the direction of the drug centre from the carrier
  // centre in the carrier frame: attached drug, and the sum of the pull-off forces
  // F_C = 1.5 pi Gamma R* of each attached drug's carrier contacts (N).
  std::vector<double> drug_histogram;
  std::vector<double> force_histogram;
  // Attached drug per layer (index 0 = layer 1): layer i holds a drug whose centre is within
  // (2i - 1) r_drug of the carrier surface (docs/methods/scenes_and_metrics.md#metrics; the distance to a sphere union is the
  // smallest distance to one of its spheres). coated: attached drug in fewer than four layers.
  std::vector<int> layers;
  bool coated = true;
  // F_C of every carrier contact of an attached drug, and per attached drug with carrier
  // contacts the sum over them; for each carrier contact, its R*, work of adhesion Gamma and the
  // carrier sub-sphere (0-based within the carrier).
  ForceDistribution contact_force;
  ForceDistribution drug_force;
  std::vector<double> contact_r_star;
  std::vector<double> contact_gamma;
  std::vector<int> contact_site;
};

// Metrics of drug 0 .. n_drug-1; removed particles count as detached.
UnitMetrics measure_unit(const World& w, int n_drug, const CarrierFrame& frame, const UnitMetricsOptions& opt);

// Drug connected to the carrier through the contact graph (directly or via drug-drug contacts).
std::vector<char> attached_drug(const World& w, std::span<const ContactInfo> contacts, int n_drug);
int count_attached_drug(const World& w, std::span<const ContactInfo> contacts, int n_drug);

// Layer (1, 2, ...) of a drug at `surface_distance` from the carrier surface (centre to surface).
int drug_layer(double surface_distance, double r_drug);

// JKR work of separation of one contact: the energy released from its zero-load equilibrium
// (a = a0, the zero-force point of the attached branch) to pull-off at delta = -delta_C, i.e.
// -jkr_energy(delta_eq). Zero for Gamma = 0.
double contact_work_of_separation(const PairMaterial& pm, const JkrScale& cs);

// Sum of contact_work_of_separation over the touching contacts (carrier-drug and drug-drug),
// each with its own pair material and R* (the sub-sphere's radius and site Gamma on a body).
struct AdhesionEnergy {
  double total_J = 0.0;
  double carrier_drug_J = 0.0;
  double drug_drug_J = 0.0;
};
AdhesionEnergy adhesion_energy(const World& w, std::span<const ContactInfo> contacts, int n_drug);

// eta = 0.5 m V^2 / E_adhesion (infinite for E_adhesion = 0 and V > 0).
double energy_ratio(double total_mass, double speed, double adhesion_energy_J);

}  // namespace admix::dem
