// SPDX-License-Identifier: MIT
// Public interface of the population-balance stage: a mean-field model of
// adhesive mixing integrated with SUNDIALS CVODE (BDF; dense analytic Jacobian, or GMRES on the
// factored model with a KLU preconditioner, SolverOptions::linear) and a kinetic Monte
// Carlo twin (Gillespie 1977) driven by the very same kernels and rates. Fixed-pivot sharing after
// Kumar & Ramkrishna, Chem. Eng. Sci. 51 (1996) 1311; exact second-moment shadow equation.
//
// Units: the model works in reference times tau = f_ref t and in numbers per carrier (carrier
// fractions sum to one, free clusters are counted per carrier). Rates below are per reference time.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "records/collision_stats.hpp"
#include "records/kernel_record.hpp"

namespace admix::pbm {

// Bad input: names the offending item (a dotted path such as "rates.impact") so that the
// command line can point at the config key. The CLI maps it to exit code 2.
class InputError : public std::invalid_argument {
 public:
  InputError(std::string item, const std::string& message);
  const std::string& item() const noexcept { return item_; }

 private:
  std::string item_;
};

// A grid of integer pivots: 0 (carriers only) or 1 .. exact_up_to, then geometric with ratio
// `ratio` up to `top` (the last pivot is exactly `top`). top = 0 chooses it automatically.
struct GridDef {
  int exact_up_to = 8;
  double ratio = 1.25;
  long top = 0;
};

// How the free part of an impacted cluster breaks up.
enum class FragmentLaw {
  KernelSet,     // largest fragment from the group's largest_fragment fit, the rest into pieces of
                 // the mean secondary size (FragmentSizeFit), exactly mass conserving
  BinaryUniform  // two pieces (j, F - j), j uniform on 1..F-1 (discrete b = 2/y)
};

// How the kernels are carried across impact speeds (kernel_speeds.cpp).
enum class SpeedModel {
  Auto,        // Regression where the set has regressions for both quantities, else Groups
  Groups,      // each f(V) bin is a mixture of the two fitted groups around it, linear in V
  Regression   // each f(V) bin gets the Beta part (a, b) of the fitted regression on log V or
               // log Delta at its own speed; bins next to a point-mass group mix the groups
};

struct KernelDef {
  records::KernelSet set;  // groups by carrier (name or id) and impact speed
  FragmentLaw fragment_law = FragmentLaw::KernelSet;
  int largest_fragment_points = 8;  // equal-probability classes for a continuous largest fraction
  SpeedModel speed_model = SpeedModel::Auto;
};

// A parametric kernel given directly ("Beta or beta-binomial capture"), mapped onto
// records::KernelSet by make_kernel_set so that fitted and parametric kernels take one path.
struct ParametricKernel {
  int carrier_id = 0;
  double speed_m_s = 0.0;
  records::BoundedFamily capture_family = records::BoundedFamily::BetaBinomial;
  double capture_alpha = 1.0, capture_beta = 1.0, capture_p0 = 0.0, capture_p1 = 0.0;
  records::BoundedFamily largest_family = records::BoundedFamily::Beta;
  double largest_alpha = 1.0, largest_beta = 1.0, largest_p0 = 0.0, largest_p1 = 0.0;
  double secondary_size_fraction = 0.0;  // mean secondary fragment size / N_0 (0: debris, size 1)
  int n_primaries = 0;                   // N_0
};
records::KernelSet make_kernel_set(const std::vector<ParametricKernel>& kernels,
                                   const std::string& name = "parametric");

// Impact-velocity distribution f(V) as a histogram (empty: a single speed, no interpolation).
struct SpeedDistribution {
  std::vector<double> bin_edges_m_s;
  std::vector<double> probability;
};

// Event rates per reference time.
struct Rates {
  // Agglomerate-carrier impacts: a free cluster of size x >= impact_min_size hits a carrier at
  // impact * s(x), s(x) = ((x - selection_offset) / selection_scale)^selection_exponent.
  double impact = 0.0;
  int impact_min_size = 2;
  double selection_offset = 0.0;
  double selection_scale = 1.0;
  double selection_exponent = 0.0;
  // Deposition (full capture) of free clusters of size <= deposition_max_size.
  double deposition = 0.0;
  int deposition_max_size = 1;
  // Detachment of single attached drug particles (per particle); a fraction redeposit_fraction
  // lands at once on a random carrier, the rest becomes free debris.
  double detachment = 0.0;
  double redeposit_fraction = 0.0;
  // Carrier-carrier collisions per carrier; per collision each drug crosses to the partner with
  // probability exchange_transfer and detaches to debris with probability exchange_detach.
  double exchange = 0.0;
  double exchange_transfer = 0.0;
  double exchange_detach = 0.0;
};

struct CarrierType {
  int id = 0;  // matches records::KernelGroup::carrier_id (when kernel_carrier is empty)
  std::string kernel_carrier;  // the fitted carrier's name (records::KernelGroup::carrier_name)
  std::string name = "carrier";
  double fraction = 1.0;  // number fraction of all carriers
  double radius_m = 50e-6;
  std::vector<double> initial_loads{0.0};  // drug particles per carrier
  std::vector<double> initial_probability{1.0};
  double first_layer_capacity = 0.0;  // 0: random-sequential-adsorption limit from the radii
};

struct Population {
  double n_carriers = 1e9;
  bool finite_size_correction = true;  // partner excludes itself (carrier-carrier collisions)
  double drug_radius_m = 2.5e-6;
  std::vector<CarrierType> types{CarrierType{}};
  std::vector<int> cluster_sizes;            // free clusters at t = 0 (primaries)
  std::vector<double> cluster_per_carrier;  // their number per carrier
};

struct Problem {
  Population population;
  Rates rates;
  KernelDef kernels;
  SpeedDistribution speeds;
  GridDef cluster_grid{8, 1.25, 0};
  GridDef carrier_grid{16, 1.25, 0};
  std::vector<double> output_times{1.0};  // reference times, ascending, > 0
};

// Rates and f(V) from DEM mixer statistics, scaled by the reference frequency: the carrier-carrier
// collision rate per carrier (collisions, not contact begins: one per encounter, the unit of
// exchange_transfer), the impact and deposition rates per free cluster (impact_rate_per_cluster,
// deposition_rate_per_cluster; deposition only where the statistics hold the exposure), f(V) the
// cluster-carrier histogram (speed_probability, else the "cluster-carrier" entry of
// speed_by_class).
// Impacts per second of one free cluster of at least impact_min_size primaries: the impact rates
// of those size bins over the free clusters per carrier they were measured with (the exposure).
// Statistics without the exposure give their impacts per carrier.
double impact_rate_per_cluster(const records::CollisionStats& stats, int impact_min_size);
// Touches per second of one free cluster of at most deposition_max_size primaries (the bins that
// hold only such sizes), the model's deposition rate; -1 for statistics without the exposure.
double deposition_rate_per_cluster(const records::CollisionStats& stats, int deposition_max_size);
void apply_collision_stats(const records::CollisionStats& stats, double reference_frequency_hz,
                           Problem& problem);

// The linear solve inside CVODE's Newton iteration.
enum class LinearSolver {
  Dense,   // every mechanism as terms, dense analytic Jacobian, dense LU (the reference)
  Krylov,  // factored right-hand side, GMRES with analytic J v, preconditioned by KLU of the
           // sparse local Jacobian (cvode_solver.cpp)
  Auto     // Krylov from auto_krylov_states states up, else Dense
};

struct SolverOptions {
  double rtol = 1e-8;
  double atol = 1e-12;
  long max_steps = 500000;
  bool analytic_jacobian = true;  // false: CVODE's difference quotients (Jacobian, or J v)
  bool constraints = true;        // CVodeSetConstraints: all states >= 0
  bool project_invariants = true; // CVodeSetProjFn: restore carrier number and drug mass
  LinearSolver linear = LinearSolver::Auto;
  long auto_krylov_states = 200;  // Auto: the Krylov path from this many states up
  int krylov_max_dim = 20;        // GMRES subspace size
  // Called with the number of output times reached (1 .. output_times.size()), for progress.
  std::function<void(std::size_t)> on_output;
};

// Observables at one time.
struct Sample {
  double time = 0.0;
  double mean_load = 0.0;          // mu: attached drug per carrier
  double second_moment = 0.0;      // S2: mean square load (shadow moment)
  double variance_attached = 0.0;  // S2 - mu^2 (population variance of the load)
  double sigma2 = 0.0;             // §6: sum (n_i - n_bar)^2 / (N_c - 1), n_bar = all drug / N_c
  double sigma0_sq = 0.0;          // §6: N_c n_bar^2 / (N_c - 1)
  double mixing_index = 0.0;       // 1 - sigma2 / sigma0_sq
  double sac_percent = 0.0;
  double free_fraction = 0.0;      // drug in free clusters / all drug
  double drug_per_carrier = 0.0;   // all drug per carrier (conserved)
  double carrier_number = 0.0;     // sum of carrier fractions (conserved, 1)
  double grid_second_moment = 0.0; // sum C_j k_j^2 (biased by the sharing; for diagnostics)
  double min_state = 0.0;          // smallest state divided by its tolerance scale
};

struct SolverStats {
  long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0, linear_setups = 0;
  long nonlinear_iterations = 0, nonlinear_failures = 0, error_test_failures = 0, projections = 0;
  LinearSolver linear = LinearSolver::Dense;  // the path taken (never Auto)
  // Krylov path: GMRES iterations, J v products, preconditioner solves, linear convergence
  // failures (jacobian_evaluations counts the local Jacobians built for the preconditioner).
  long linear_iterations = 0, jtimes_evaluations = 0, preconditioner_solves = 0, linear_failures = 0;
  int last_order = 0;
  double last_step = 0.0;
  long n_states = 0;
  double wall_s = 0.0;
};

// Where the impact kernels were used beyond the speeds they were fitted at.
struct KernelSpeedReport {
  SpeedModel used = SpeedModel::Groups;
  bool extrapolated = false;           // some f(V) mass lies outside a carrier's fitted speeds
  double extrapolated_probability = 0.0;  // largest such f(V) mass over the carrier types
  std::vector<std::string> warnings;   // one line per carrier type that extrapolates
};
// The report of the kernels a problem would use (empty when there are no impacts).
KernelSpeedReport kernel_speed_report(const Problem& problem);

struct MeanFieldResult {
  std::vector<double> cluster_pivots, carrier_pivots;
  std::vector<Sample> samples;  // t = 0 first, then output_times
  std::vector<std::vector<double>> cluster_distribution;  // per sample, per cluster pivot
  std::vector<std::vector<double>> carrier_distribution;  // per sample, type-major pivots
  double mass_drift = 0.0;       // max |drug(t) - drug(0)| / drug(0)
  double carrier_drift = 0.0;    // max |carriers(t) - carriers(0)|
  double top_fraction = 0.0;     // max fraction of carriers on the top load pivot (grid too short?)
  KernelSpeedReport kernel_speeds;
  SolverStats stats;
};

MeanFieldResult solve_mean_field(const Problem& problem, const SolverOptions& options = {});

struct KmcOptions {
  int replicates = 16;
  std::uint64_t seed = 1;
  int n_carriers = 0;  // 0: round(population.n_carriers)
  long max_events = 200000000;
  // Called (from any thread, one call at a time) with the number of replicates finished.
  std::function<void(int)> on_replicate;
};

struct KmcSeries {
  std::vector<double> mean, std_error;  // over replicates, per output time (t = 0 first)
};

struct KmcResult {
  std::vector<double> times;
  KmcSeries mean_load, second_moment, variance_attached, sigma2, mixing_index, sac_percent,
      free_fraction;
  int n_carriers = 0;
  int replicates = 0;
  long events = 0;
  double wall_s = 0.0;
};

KmcResult run_kmc(const Problem& problem, const KmcOptions& options = {});

// Every problem of a problem, each naming its item (empty: a valid problem).
std::vector<InputError> problems(const Problem& problem);
// Checks a problem and throws InputError naming the first bad item.
void validate(const Problem& problem);

}  // namespace admix::pbm
