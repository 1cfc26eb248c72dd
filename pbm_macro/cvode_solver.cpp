// SPDX-License-Identifier: MIT
// Mean-field integration with SUNDIALS 6.4 CVODE, BDF with Newton iteration and one of two linear
// solves (SolverOptions::linear):
// - dense: the analytic dense Jacobian of the term list (model.hpp) and dense LU, O(n^3) per setup;
// - Krylov: the factored right-hand side (factored_terms.hpp), GMRES (SPGMR) with the analytic
//   J v of the product rule (CVodeSetJacTimes) and left preconditioning by P = I - gamma J_local,
//   where J_local is the term list's sparse part plus the loss diagonal of the factored mechanisms,
//   factored by KLU (sunlinsol_klu) and refactored at every preconditioner setup
//   (CVodeSetPreconditioner; the saved J_local is reused while CVODE says jok).
// Order of calls as in the CVODE serial examples: context,
// vector, CVodeCreate, CVodeInit, tolerances, matrix + linear solver, Jacobian, user data,
// constraints, CVode loop, statistics; every handle is owned by a unique_ptr with its deleter and
// the context is freed last. Non-negativity is enforced by CVodeSetConstraints, never by
// clipping inside the right-hand side.
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "pbm_macro/model.hpp"

namespace admix::pbm {
namespace {

// RAII holders: SUNDIALS handle types are pointers to opaque structs.
struct ContextDeleter {
  void operator()(std::remove_pointer_t<SUNContext>* c) const {
    SUNContext ctx = c;
    SUNContext_Free(&ctx);
  }
};
struct VectorDeleter {
  void operator()(std::remove_pointer_t<N_Vector>* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(std::remove_pointer_t<SUNMatrix>* m) const { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(std::remove_pointer_t<SUNLinearSolver>* s) const { SUNLinSolFree(s); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using SolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter>;
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

void check(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE: ") + call + " failed with flag " + std::to_string(flag));
}

struct Preconditioner;

struct UserData {
  const Model* model = nullptr;
  double rtol = 0.0;
  const double* atol = nullptr;
  std::vector<double> w;
  Preconditioner* preconditioner = nullptr;
};

int rhs_callback(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
  static_cast<UserData*>(user)->model->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  return 0;
}


// CVODE's constraint handling may trim single components of the correction, which would break
// the linear invariants; this projection (CVODE's projection interface, called after the
// constraint check of each step) restores them in the tolerance-weighted metric, so that carrier
// number and drug mass hold to round-off whatever rtol.
int proj_callback(sunrealtype, N_Vector ycur, N_Vector corr, sunrealtype, N_Vector err, void* user) {
  auto* u = static_cast<UserData*>(user);
  const double* y = N_VGetArrayPointer(ycur);
  const std::size_t n = u->w.size();
  for (std::size_t i = 0; i < n; ++i) u->w[i] = u->atol[i] + u->rtol * std::abs(y[i]);
  u->model->project(N_VGetArrayPointer(ycur), N_VGetArrayPointer(corr), err ? N_VGetArrayPointer(err) : nullptr,
                    u->w.data());
  return 0;
}

int jac_callback(sunrealtype, N_Vector y, N_Vector, SUNMatrix j, void* user, N_Vector, N_Vector, N_Vector) {
  static_cast<UserData*>(user)->model->jacobian(N_VGetArrayPointer(y), SUNDenseMatrix_Data(j), SUNDenseMatrix_Rows(j));
  return 0;
}

// Krylov path. J v at the current Newton iterate: the functionals of y are cached once per
// linear solve (jtsetup), then each product costs those of v and two convolutions per type.
int jtsetup_callback(sunrealtype, N_Vector y, N_Vector, void* user) {
  static_cast<UserData*>(user)->model->jtimes_setup(N_VGetArrayPointer(y));
  return 0;
}

int jtimes_callback(N_Vector v, N_Vector jv, sunrealtype, N_Vector y, N_Vector, void* user, N_Vector) {
  static_cast<UserData*>(user)->model->jtimes(N_VGetArrayPointer(y), N_VGetArrayPointer(v), N_VGetArrayPointer(jv));
  return 0;
}

struct Preconditioner {
  SUNMatrix p = nullptr;         // I - gamma J_local (CSC)
  SUNLinearSolver klu = nullptr;
  std::vector<double> jac;       // J_local values, kept while CVODE reports jok
};

int psetup_callback(sunrealtype, N_Vector y, N_Vector, sunbooleantype jok, sunbooleantype* jcur, sunrealtype gamma,
                    void* user) {
  auto* u = static_cast<UserData*>(user);
  Preconditioner& pc = *u->preconditioner;
  if (!jok) u->model->local_jacobian(N_VGetArrayPointer(y), pc.jac.data());
  *jcur = jok ? SUNFALSE : SUNTRUE;
  double* a = SUNSparseMatrix_Data(pc.p);
  for (std::size_t k = 0; k < pc.jac.size(); ++k) a[k] = -gamma * pc.jac[k];
  for (long d : u->model->local_diagonal()) a[d] += 1.0;
  // A failed factorisation is recoverable: CVODE retries with a fresh J_local or a smaller step.
  return SUNLinSolSetup(pc.klu, pc.p) == SUNLS_SUCCESS ? 0 : 1;
}

int psolve_callback(sunrealtype, N_Vector, N_Vector, N_Vector r, N_Vector z, sunrealtype, sunrealtype, int, void* user) {
  Preconditioner& pc = *static_cast<UserData*>(user)->preconditioner;
  return SUNLinSolSolve(pc.klu, pc.p, z, r, 0.0) == SUNLS_SUCCESS ? 0 : 1;
}

}  // namespace

static LinearSolver choose_linear_solver(const Problem& problem, const SolverOptions& options) {
  if (options.linear != LinearSolver::Auto) return options.linear;
  // The state count needs the grids only: a dense-path Model would build the whole term list.
  validate(problem);
  const Grid clusters = make_grid(problem.cluster_grid, 1,
                                  problem.cluster_grid.top > 0 ? problem.cluster_grid.top : largest_initial_cluster(problem),
                                  "cluster_grid");
  const Grid loads = make_grid(problem.carrier_grid, 0,
                               problem.carrier_grid.top > 0 ? problem.carrier_grid.top : automatic_carrier_top(problem),
                               "carrier_grid");
  const long n_types = static_cast<long>(problem.population.types.size());
  const long n = clusters.size() + n_types * (loads.size() + 2);
  return n >= options.auto_krylov_states ? LinearSolver::Krylov : LinearSolver::Dense;
}

MeanFieldResult solve_mean_field(const Problem& problem, const SolverOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const LinearSolver linear = choose_linear_solver(problem, options);
  const bool krylov = linear == LinearSolver::Krylov;
  const Model model(problem, krylov ? Assembly::Factored : Assembly::Terms);
  const sunindextype n = model.size();
  MeanFieldResult res;
  res.cluster_pivots = model.clusters().pivots();
  res.carrier_pivots = model.loads().pivots();
  res.kernel_speeds = kernel_speed_report(problem);

  // The context is declared first so that it is destroyed last.
  SUNContext raw_ctx = nullptr;
  check(SUNContext_Create(nullptr, &raw_ctx), "SUNContext_Create");
  const ContextPtr ctx(raw_ctx);
  const VectorPtr y(N_VNew_Serial(n, raw_ctx));
  const VectorPtr abstol(N_VNew_Serial(n, raw_ctx));
  const VectorPtr constraints(N_VNew_Serial(n, raw_ctx));
  if (!y || !abstol || !constraints) throw std::runtime_error("CVODE: cannot allocate vectors");
  double* yd = N_VGetArrayPointer(y.get());
  double* ad = N_VGetArrayPointer(abstol.get());
  const auto& y0 = model.initial_state();
  const auto& scale = model.scale();
  for (sunindextype i = 0; i < n; ++i) {
    yd[i] = y0[static_cast<std::size_t>(i)];
    ad[i] = options.atol * scale[static_cast<std::size_t>(i)];
  }
  N_VConst(1.0, constraints.get());  // every state >= 0

  // Dense: matrix and LU for CVODE. Krylov: SPGMR for CVODE, and the sparse matrix and KLU that
  // only the preconditioner uses.
  MatrixPtr a, p_matrix;
  SolverPtr ls, klu;
  Preconditioner pc;
  if (krylov) {
    const auto& cs = model.local_column_starts();
    const auto& rows = model.local_rows();
    p_matrix.reset(SUNSparseMatrix(n, n, static_cast<sunindextype>(rows.size()), CSC_MAT, raw_ctx));
    if (!p_matrix) throw std::runtime_error("CVODE: cannot allocate the sparse preconditioner matrix");
    sunindextype* ptr = SUNSparseMatrix_IndexPointers(p_matrix.get());
    sunindextype* idx = SUNSparseMatrix_IndexValues(p_matrix.get());
    for (std::size_t c = 0; c < cs.size(); ++c) ptr[c] = static_cast<sunindextype>(cs[c]);
    for (std::size_t k = 0; k < rows.size(); ++k) idx[k] = static_cast<sunindextype>(rows[k]);
    klu.reset(SUNLinSol_KLU(y.get(), p_matrix.get(), raw_ctx));
    ls.reset(SUNLinSol_SPGMR(y.get(), SUN_PREC_LEFT, options.krylov_max_dim, raw_ctx));
    if (!klu || !ls) throw std::runtime_error("CVODE: cannot allocate the KLU or SPGMR solver");
    check(SUNLinSolInitialize(klu.get()), "SUNLinSolInitialize (KLU)");
    pc.p = p_matrix.get();
    pc.klu = klu.get();
    pc.jac.assign(rows.size(), 0.0);
  } else {
    a.reset(SUNDenseMatrix(n, n, raw_ctx));
    if (a) ls.reset(SUNLinSol_Dense(y.get(), a.get(), raw_ctx));
    if (!a || !ls) throw std::runtime_error("CVODE: cannot allocate the dense matrix or solver");
  }
  // Declared after the solver objects so that CVodeFree runs before they are freed.
  std::unique_ptr<void, CvodeDeleter> mem(CVodeCreate(CV_BDF, raw_ctx));
  if (!mem) throw std::runtime_error("CVODE: CVodeCreate failed");
  check(CVodeInit(mem.get(), rhs_callback, 0.0, y.get()), "CVodeInit");
  check(CVodeSVtolerances(mem.get(), options.rtol, abstol.get()), "CVodeSVtolerances");
  // Before the linear solver: CVODE hands its user data to the preconditioner and J v callbacks
  // when they are attached.
  UserData user{&model, options.rtol, ad, std::vector<double>(static_cast<std::size_t>(n)), &pc};
  check(CVodeSetUserData(mem.get(), &user), "CVodeSetUserData");
  check(CVodeSetLinearSolver(mem.get(), ls.get(), krylov ? nullptr : a.get()), "CVodeSetLinearSolver");
  if (krylov) {
    if (options.analytic_jacobian) check(CVodeSetJacTimes(mem.get(), jtsetup_callback, jtimes_callback), "CVodeSetJacTimes");
    check(CVodeSetPreconditioner(mem.get(), psetup_callback, psolve_callback), "CVodeSetPreconditioner");
  } else if (options.analytic_jacobian) {
    check(CVodeSetJacFn(mem.get(), jac_callback), "CVodeSetJacFn");
  }
  if (options.project_invariants) check(CVodeSetProjFn(mem.get(), proj_callback), "CVodeSetProjFn");
  check(CVodeSetMaxNumSteps(mem.get(), options.max_steps), "CVodeSetMaxNumSteps");
  if (options.constraints) check(CVodeSetConstraints(mem.get(), constraints.get()), "CVodeSetConstraints");

  const double drug0 = model.drug_per_carrier(yd);
  const double carriers0 = model.carrier_number(yd);
  const auto record = [&](double t) {
    Sample s = model.observe(t, yd);
    res.mass_drift = std::max(res.mass_drift, std::abs(s.drug_per_carrier - drug0) / drug0);
    res.carrier_drift = std::max(res.carrier_drift, std::abs(s.carrier_number - carriers0));
    double top = 0.0;
    const Layout& L = model.layout();
    for (int t2 = 0; t2 < L.n_types; ++t2) top += yd[L.carrier(t2, L.n_loads - 1)];
    res.top_fraction = std::max(res.top_fraction, top);
    res.samples.push_back(s);
    res.cluster_distribution.emplace_back(yd, yd + L.n_clusters);
    res.carrier_distribution.emplace_back(yd + L.carrier(0, 0), yd + L.carrier(0, 0) + L.n_types * L.n_loads);
  };
  record(0.0);
  sunrealtype t = 0.0;
  for (double tout : problem.output_times) {
    // Land on tout (no interpolation), so that the reported state is a projected step.
    check(CVodeSetStopTime(mem.get(), tout), "CVodeSetStopTime");
    const int flag = CVode(mem.get(), tout, y.get(), &t, CV_NORMAL);
    if (flag < 0)
      throw std::runtime_error("CVODE failed at t = " + std::to_string(t) + " (flag " + std::to_string(flag) +
                               ", " + CVodeGetReturnFlagName(flag) + ")");
    if (options.project_invariants) {
      // CVODE's constraint check may trim a component after the step's projection; the next step
      // projects again, and the reported copy gets the same projection now.
      for (sunindextype i = 0; i < n; ++i) user.w[static_cast<std::size_t>(i)] = ad[i] + options.rtol * std::abs(yd[i]);
      model.project(yd, nullptr, nullptr, user.w.data());
    }
    record(tout);
    if (options.on_output) options.on_output(res.samples.size() - 1);
  }

  long v = 0;
  auto& st = res.stats;
  CVodeGetNumSteps(mem.get(), &v), st.steps = v;
  CVodeGetNumRhsEvals(mem.get(), &v), st.rhs_evaluations = v;
  CVodeGetNumLinRhsEvals(mem.get(), &v), st.rhs_evaluations += v;  // difference-quotient Jacobian
  CVodeGetNumJacEvals(mem.get(), &v), st.jacobian_evaluations = v;
  CVodeGetNumLinSolvSetups(mem.get(), &v), st.linear_setups = v;
  CVodeGetNumNonlinSolvIters(mem.get(), &v), st.nonlinear_iterations = v;
  CVodeGetNumNonlinSolvConvFails(mem.get(), &v), st.nonlinear_failures = v;
  CVodeGetNumErrTestFails(mem.get(), &v), st.error_test_failures = v;
  if (options.project_invariants) CVodeGetNumProjEvals(mem.get(), &v), st.projections = v;
  st.linear = linear;
  if (krylov) {
    CVodeGetNumPrecEvals(mem.get(), &v), st.jacobian_evaluations = v;
    CVodeGetNumLinIters(mem.get(), &v), st.linear_iterations = v;
    CVodeGetNumJtimesEvals(mem.get(), &v), st.jtimes_evaluations = v;
    CVodeGetNumPrecSolves(mem.get(), &v), st.preconditioner_solves = v;
    CVodeGetNumLinConvFails(mem.get(), &v), st.linear_failures = v;
  }
  int order = 0;
  CVodeGetLastOrder(mem.get(), &order), st.last_order = order;
  sunrealtype h = 0.0;
  CVodeGetLastStep(mem.get(), &h), st.last_step = h;
  st.n_states = n;
  st.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

namespace {

// Impacts per second of one free cluster, over the size bins that `take` selects: their rates
// over their recorded exposure; -1 when the statistics hold no exposure.
template <class Take>
double rate_per_cluster(const records::CollisionStats& stats, Take take) {
  const auto& rate = stats.cluster_carrier_rate_per_s;
  const auto& exposure = stats.free_clusters_per_carrier;
  const auto& edges = stats.cluster_size_edges;
  if (exposure.empty() || exposure.size() != rate.size() || edges.size() != rate.size() + 1) return -1.0;
  double hits = 0.0, clusters = 0.0;
  for (std::size_t b = 0; b < rate.size(); ++b) {
    if (!take(edges[b], edges[b + 1] - 1)) continue;  // the bin holds sizes edges[b] .. edges[b + 1] - 1
    hits += rate[b];
    clusters += exposure[b];
  }
  return clusters > 0.0 ? hits / clusters : 0.0;
}

}  // namespace

double impact_rate_per_cluster(const records::CollisionStats& stats, int impact_min_size) {
  // The model's impacts concern clusters from impact_min_size on: the bins that hold such sizes.
  const double r = rate_per_cluster(stats, [&](int, int largest) { return largest >= impact_min_size; });
  // Statistics without their exposure (older results) give impacts per carrier, which is the rate
  // per cluster only with one free cluster per carrier.
  return r >= 0.0 ? r : stats.agglomerate_carrier_rate_per_s;
}

double deposition_rate_per_cluster(const records::CollisionStats& stats, int deposition_max_size) {
  // Bins that hold only sizes up to deposition_max_size; -1 without the exposure.
  return rate_per_cluster(stats, [&](int, int largest) { return largest <= deposition_max_size; });
}

void apply_collision_stats(const records::CollisionStats& stats, double reference_frequency_hz, Problem& problem) {
  if (!(reference_frequency_hz > 0.0)) throw InputError("reference_frequency", "must be > 0");
  if (stats.carrier_carrier_rate_per_s < 0.0) throw InputError("collision_stats.carrier_carrier_rate", "negative rate");
  if (stats.agglomerate_carrier_rate_per_s < 0.0)
    throw InputError("collision_stats.agglomerate_carrier_rate", "negative rate");
  problem.rates.exchange = stats.carrier_carrier_rate_per_s / reference_frequency_hz;
  problem.rates.impact = impact_rate_per_cluster(stats, problem.rates.impact_min_size) / reference_frequency_hz;
  // The touches of the smallest clusters count as their deposition: every touch a capture, as
  // for impacts below the JKR sticking velocity (statistics without the exposure keep the
  // configured deposition rate).
  if (const double dep = deposition_rate_per_cluster(stats, problem.rates.deposition_max_size); dep >= 0.0)
    problem.rates.deposition = dep / reference_frequency_hz;
  if (!stats.speed_probability.empty()) {
    problem.speeds.bin_edges_m_s = stats.speed_bin_edges_m_s;
    problem.speeds.probability = stats.speed_probability;
  } else {
    // The mixers record f(V) per pair class; the impact kernels need the cluster-carrier one.
    for (const auto& h : stats.speed_by_class) {
      if (h.pair_class != "cluster-carrier" || h.probability.empty() || h.n_events == 0) continue;
      problem.speeds.bin_edges_m_s = h.bin_edges_m_s;
      problem.speeds.probability = h.probability;
    }
  }
  // A mixer that saw no cluster impact has no f(V) and an impact rate of 0: the speed then
  // never matters; one bin at rest keeps the problem well formed.
  if (problem.rates.impact == 0.0 && problem.speeds.probability.empty()) {
    problem.speeds.bin_edges_m_s = {0.0, 1e-3};
    problem.speeds.probability = {1.0};
  }
  if (stats.n_carriers > 0) problem.population.n_carriers = stats.n_carriers;
}

}  // namespace admix::pbm
