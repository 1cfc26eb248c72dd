// SPDX-License-Identifier: MIT
// Blend metrics of a mixer (Papers I, II and V of the thesis), as pure functions on plain arrays
// (roles, carrier membership, positions, the touching-contact list), so that any code's dump is
// measured with the same definitions:
//   * attachment: a drug (or fines) particle belongs to the carrier it reaches first through a
//     chain of touching contacts that passes no other carrier (multi-source breadth-first search
//     from every carrier; hop 1 = direct contact, the monolayer; more = indirect, multilayer);
//   * mixing index M = 1 - (sigma / sigma_0)^2 with sigma^2 = sum_i (n_i - n_bar)^2 / (N_c - 1),
//     n_bar = N_drug / N_c, sigma_0^2 = N_c n_bar^2 / (N_c - 1) (no drug on any carrier): M = 0
//     for the segregated state, 1 for equal loads;
//   * surface area coverage SAC = sum_i n_i^(1) pi r_d^2 / sum_i 4 pi R_i^2 x 100 % (n_i^(1): drug
//     in direct contact with carrier i; for equal carriers this is sum n_i^(1) pi r_d^2 / (N_c 4 pi
//     R_c^2));
//   * layers: a drug whose centre lies within (2 l - 1) r_d of its carrier's surface is in layer l
//     (distance to the sphere, or to the sub-sphere union of a multisphere carrier); a carrier with
//     drug in fewer than four layers is coated;
//   * damage ratio D_r = (C_0 - C) / C_0 over drug-drug contacts, the drug coordination number
//     against its value at the start of the drive, contact counts per pair class, the free drug
//     fraction (debris), clusters of free drug (contact graph, and DBSCAN with eps = one drug
//     diameter, MinPts = 5), and carrier lumps: carriers joined through one drug/fines cluster or
//     touching each other (Paper II's "lumping");
//   * the Stokes-like number of Paper II: St = W_walls / (C_0 W_c), W_walls the work done by the
//     moving walls, C_0 the drug-drug contacts at the start and W_c = (Gamma_ff^5 R*^4 / E*^2)^(1/3)
//     the work scale of one drug-drug contact; Lambda = Gamma_ff / Gamma_fc.
#pragma once

#include "dem_micro/scenes/metrics.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace admix::dem {

enum class Role : int { Carrier = 0, Drug = 1, Fines = 2, StandIn = 3 };

// The state of a blend as the metrics read it.
struct BlendInput {
  std::span<const Eigen::Vector3d> position;  // per particle
  std::span<const double> radius;             // per particle
  std::span<const int> role;                  // per particle (Role)
  std::span<const int> carrier_of;            // per particle: carrier index of a carrier particle, else -1
  std::span<const IndexPair> touching;        // touching contacts (i < j not required)
  std::span<const double> carrier_radius;     // per carrier: its (volume-equivalent) radius
  double drug_radius = 0.0;
};

struct MixerSample {
  double time = 0.0;             // s since the start of the drive
  std::int64_t step = 0;
  double mixing_index = 0.0;
  double sac_percent = 0.0;
  double coated_fraction = 0.0;  // carriers with drug in 1-3 layers / N_c
  double damage_ratio = 0.0;
  double coordination_ratio = 1.0;  // drug-drug contacts per drug / the same at the start
  double free_fraction = 0.0;    // drug attached to no carrier / N_drug
  int n_drug = 0;
  int n_attached = 0;
  int n_direct = 0;              // drug touching a carrier
  int n_indirect = 0;            // attached through other particles only
  std::int64_t drug_drug = 0, drug_carrier = 0, fines_fines = 0, fines_carrier = 0, fines_drug = 0;
  std::int64_t carrier_carrier = 0;  // touching carrier-carrier contacts (sub-sphere pairs)
  std::vector<int> layer_counts;  // attached drug per layer 1, 2, ...
  int n_free_clusters = 0;        // components of the free drug/fines contact graph (singletons included)
  int largest_free_cluster = 0;
  int n_dbscan_clusters = 0;      // DBSCAN on the free drug
  int n_lumps = 0;                // carrier clusters of two or more carriers
  int largest_lump = 1;
  std::array<double, 4> ke_translational{};  // J, by Role
  std::array<double, 4> ke_rotational{};
  double wall_work_J = 0.0;      // cumulative since the start of the drive
  double stokes = 0.0;           // St (0 without drug-drug contacts at the start)
  std::vector<int> load;         // drug per carrier
  std::vector<int> free_cluster_sizes;  // drug primaries in each free cluster (descending)
};

// What measure_blend derives besides the sample (for the collision statistics).
struct Attachment {
  std::vector<int> owner;     // per particle: carrier index a drug/fines particle is attached to, -1 free
  std::vector<int> hops;      // per particle: contacts to its carrier (1 direct), 0 free or carrier
  std::vector<int> free_cluster;  // per particle: component label among free drug/fines, -1 otherwise
  std::vector<int> free_cluster_size;  // per label
};

Attachment attach_to_carriers(const BlendInput& in, int n_carriers);

// The sample's graph metrics (everything but time, step, energies, work and St), given the
// drug-drug contact and coordination counts at the start (0: this is the start).
MixerSample measure_blend(const BlendInput& in, int n_carriers, std::int64_t initial_drug_drug,
                          Attachment* attachment = nullptr);

// M = 1 - sigma^2 / sigma_0^2 (see above); 0 when there is no drug; needs N_c >= 2.
double mixing_index(std::span<const int> load, int n_drug);

// Work scale of one contact, (Gamma^5 R*^4 / E*^2)^(1/3), J.
double contact_work_scale(double gamma, double r_star, double e_star);

// Paper II's four regimes, from the time series: rules with their thresholds.
struct RegimeRules {
  double good_mixing_index = 0.5;    // final M at least this ...
  double debris_fraction = 0.2;      // ... and free drug below this: "sufficient"
  double excess_damage = 0.3;        // free drug at least debris_fraction with D_r above this: "excess"
  double plateau_window = 0.2;       // the final state: mean over the last 20 % of the samples
};
// "sufficient", "excess", "insufficient-coalescence" (Lambda > 1: agglomerates stay and join),
// "insufficient-jamming" (Lambda <= 1: drug bridges carriers into lumps); "" without samples or drug.
std::string classify_regime(std::span<const MixerSample> samples, double lambda, const RegimeRules& rules = {});

// Whether the blend has stopped changing, so that the final state (and the regime read from it)
// is the blend's end point and not a moment of a drive that stopped too early. With m and f the
// means of M and of the free drug fraction over the final window (the regime's window), the
// settled stretch starts at the earliest sample after which every sample has |M - m| <= m_tol
// and |free - f| <= free_tol; the plateau is reached when that stretch spans at least
// hold_fraction of the samples (by default twice the final window: the blend held still for as
// long again before the window the verdict is read from).
struct PlateauRules {
  double mixing_index_tol = 0.05;  // M moves by 1/N_c-sized steps; 0.05 allows one or two captures
  double free_fraction_tol = 0.02; // about one agglomerate of 20 in 1200 drug either way
  double window = 0.2;             // the final window (as RegimeRules::plateau_window)
  double hold_fraction = 0.4;
};
struct Plateau {
  bool reached = false;
  double since_s = 0.0;            // time (since the start of the drive) the settled stretch starts
  double settled_fraction = 0.0;   // fraction of the samples in the settled stretch
};
Plateau find_plateau(std::span<const MixerSample> samples, const PlateauRules& rules = {});

}  // namespace admix::dem
