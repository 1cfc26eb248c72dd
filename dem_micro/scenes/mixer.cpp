// SPDX-License-Identifier: MIT
// Small-batch mixers (mixer.hpp): validation, the cell's walls, seeded filling without overlaps,
// the world, settling, the drive with its samples, and the collision statistics
// (mixer_stats.cpp).
#include "dem_micro/scenes/mixer.hpp"

#include "dem_micro/engine/byte_archive.hpp"
#include "dem_micro/scenes/mixer_stats.hpp"
#include "dem_micro/scenes/seeded_random.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace admix::dem {
namespace {

using V3 = Eigen::Vector3d;

constexpr std::uint64_t kFillStream = 0x6d697866ULL;    // "mixf"
constexpr std::uint64_t kOrientStream = 0x6d69786fULL;  // "mixo"

void fail(const std::string& what) { throw std::invalid_argument("mixer: " + what); }
std::size_t uz(int k) { return static_cast<std::size_t>(k); }
double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Radius about the centroid that holds every primary of an agglomerate template.
double template_radius(const std::vector<V3>& a, double r) {
  double b = 0.0;
  for (const V3& x : a) b = std::max(b, x.norm() + r);
  return b;
}
double body_radius(const CarrierBody& c) {
  double b = 0.0;
  for (std::size_t k = 0; k < c.offsets.size(); ++k) b = std::max(b, c.offsets[k].norm() + c.radii[k]);
  return b;
}
double body_equivalent_radius(const CarrierBody& c, double density) {
  return std::cbrt(c.mass / density * 3.0 / (4.0 * std::numbers::pi));
}

// Equal-probability classes of a log-normal radius: class k holds quantiles [k/K, (k+1)/K], its
// radius the class median quantile (k + 1/2)/K.
std::vector<double> size_class_radii(double median, double gsd, int classes) {
  std::vector<double> r;
  for (int k = 0; k < classes; ++k) {
    const double q = (k + 0.5) / classes;
    // Inverse standard normal by bisection on erfc (classes are few; no library quantile needed
    // for one value each).
    double lo = -10.0, hi = 10.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (0.5 * std::erfc(-mid / std::numbers::sqrt2) < q ? lo : hi) = mid;
    }
    r.push_back(median * std::exp(std::log(gsd) * 0.5 * (lo + hi)));
  }
  return r;
}

// Sizes of the loaded objects: the agglomerate stand-in sphere, the carriers.
double stand_in_radius(const MixerDef& d, std::size_t n_primaries) {
  return d.drug.radius * std::cbrt(static_cast<double>(n_primaries) / d.agglomerate_packing_fraction);
}

// The cell: the region a centre at bounding radius b may take, and the walls.
struct Cell {
  double volume = 0.0;
  std::vector<WallDef> walls;
};

Cell make_cell(const MixerDef& d) {
  Cell c;
  if (d.kind == MixerKind::Couette) {
    const CouetteCell& cc = d.couette;
    c.volume = std::numbers::pi * (cc.outer_radius * cc.outer_radius - cc.inner_radius * cc.inner_radius) * cc.height;
    WallMotion spin;
    spin.rotation_axis = V3::UnitZ();
    spin.angular_velocity = cc.angular_velocity;
    spin.start_time = d.settle_time;
    spin.spin_up_time = cc.spin_up_time;
    WallDef inner{.name = "inner", .kind = WallKind::CylinderOutside, .point = V3::Zero(), .direction = V3::UnitZ(),
                  .radius = cc.inner_radius, .material = d.wall_material, .work_of_adhesion = d.wall_work_of_adhesion};
    inner.axial_min = 0.0;
    inner.axial_max = cc.height;
    WallDef outer = inner;
    outer.name = "outer";
    outer.kind = WallKind::CylinderInside;
    outer.radius = cc.outer_radius;
    (cc.rotate_outer ? outer : inner).motion = spin;
    WallDef bottom{.name = "bottom", .kind = WallKind::Plane, .point = V3::Zero(), .direction = V3::UnitZ(),
                   .material = d.wall_material, .work_of_adhesion = d.wall_work_of_adhesion};
    bottom.inner_radius = cc.inner_radius;
    bottom.outer_radius = cc.outer_radius;
    WallDef top = bottom;
    top.name = "top";
    top.point = V3(0.0, 0.0, cc.height);
    top.direction = -V3::UnitZ();
    c.walls = {inner, outer, bottom, top};
  } else {
    const VibratingCell& vc = d.vibrating;
    c.volume = vc.size.prod();
    WallMotion shake;
    shake.amplitude = vc.amplitude;
    shake.frequency = vc.frequency;
    shake.start_time = d.settle_time;
    c.walls = make_box_walls(V3::Zero(), vc.size, d.wall_material, d.wall_work_of_adhesion, shake, "cell");
  }
  return c;
}

// A random centre for an object of bounding radius b inside the cell.
V3 random_centre(const MixerDef& d, double b, SeededStream& rng) {
  if (d.kind == MixerKind::Couette) {
    const CouetteCell& cc = d.couette;
    const double r0 = cc.inner_radius + b, r1 = cc.outer_radius - b;
    const double r = std::sqrt(r0 * r0 + rng.uniform() * (r1 * r1 - r0 * r0));
    const double phi = 2.0 * std::numbers::pi * rng.uniform();
    return V3(r * std::cos(phi), r * std::sin(phi), rng.uniform(b, cc.height - b));
  }
  const V3& L = d.vibrating.size;
  return V3(rng.uniform(b, L.x() - b), rng.uniform(b, L.y() - b), rng.uniform(b, L.z() - b));
}

// Random sequential addition of bounding spheres with a uniform hash grid (cell = the largest
// bounding diameter): each object gets fill_attempts tries.
class Filler {
 public:
  Filler(const MixerDef& d, double b_max) : def_(d), cell_(2.0 * b_max), rng_(d.seed, kFillStream) {}
  V3 place(double b, const std::string& what) {
    for (int t = 0; t < def_.fill_attempts; ++t) {
      const V3 x = random_centre(def_, b, rng_);
      if (free_at(x, b)) {
        add(x, b);
        return x;
      }
    }
    std::ostringstream os;
    os << "the load does not fit the cell: " << what << " could not be placed without overlap in "
       << def_.fill_attempts << " tries (" << centres_.size() << " objects placed, solid fraction "
       << placed_volume_ / make_cell(def_).volume << "); enlarge the cell or load less";
    fail(os.str());
    return V3::Zero();
  }

 private:
  using Key = std::uint64_t;
  Key key(long ix, long iy, long iz) const {
    return (static_cast<Key>(ix + (1L << 20)) << 42) ^ (static_cast<Key>(iy + (1L << 20)) << 21) ^
           static_cast<Key>(iz + (1L << 20));
  }
  long idx(double v) const { return static_cast<long>(std::floor(v / cell_)); }
  bool free_at(const V3& x, double b) const {
    const long ix = idx(x.x()), iy = idx(x.y()), iz = idx(x.z());
    for (long a = ix - 1; a <= ix + 1; ++a)
      for (long c = iy - 1; c <= iy + 1; ++c)
        for (long e = iz - 1; e <= iz + 1; ++e) {
          const auto it = grid_.find(key(a, c, e));
          if (it == grid_.end()) continue;
          for (int k : it->second) {
            const double s = b + radii_[uz(k)];
            if ((centres_[uz(k)] - x).squaredNorm() < s * s) return false;
          }
        }
    return true;
  }
  void add(const V3& x, double b) {
    grid_[key(idx(x.x()), idx(x.y()), idx(x.z()))].push_back(static_cast<int>(centres_.size()));
    centres_.push_back(x);
    radii_.push_back(b);
    placed_volume_ += sphere_volume(b);
  }
  const MixerDef& def_;
  double cell_;
  SeededStream rng_;
  std::unordered_map<Key, std::vector<int>> grid_;
  std::vector<V3> centres_;
  std::vector<double> radii_;
  double placed_volume_ = 0.0;
};

// The principal frame of a rigid clump of equal spheres: offsets rotated into it, inertia.
struct Clump {
  std::vector<V3> offsets;
  V3 inertia = V3::Zero();
  double mass = 0.0;
};
Clump make_clump(const std::vector<V3>& primaries, double r, double density) {
  const double m = density * sphere_volume(r);
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (const V3& x : primaries)
    I += m * (x.squaredNorm() * Eigen::Matrix3d::Identity() - x * x.transpose()) +
         0.4 * m * r * r * Eigen::Matrix3d::Identity();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  Eigen::Matrix3d R = es.eigenvectors();  // columns: principal axes in the template frame
  if (R.determinant() < 0.0) R.col(2) = -R.col(2);
  Clump c;
  for (const V3& x : primaries) c.offsets.push_back(R.transpose() * x);
  c.inertia = es.eigenvalues();
  c.mass = m * static_cast<double>(primaries.size());
  return c;
}

constexpr std::uint64_t kCheckpointMagic = 0x61646d69786d6978ULL;  // "admixmix"

void put_sample(ByteWriter& w, const MixerSample& s) {
  w.put(std::vector<double>{s.time, s.mixing_index, s.sac_percent, s.coated_fraction, s.damage_ratio,
                            s.coordination_ratio, s.free_fraction, s.wall_work_J, s.stokes});
  w.put(std::vector<std::int64_t>{s.step, s.n_drug, s.n_attached, s.n_direct, s.n_indirect, s.drug_drug,
                                  s.drug_carrier, s.fines_fines, s.fines_carrier, s.fines_drug, s.carrier_carrier,
                                  s.n_free_clusters, s.largest_free_cluster, s.n_dbscan_clusters, s.n_lumps,
                                  s.largest_lump});
  w.put(s.layer_counts);
  w.put(s.load);
  w.put(s.free_cluster_sizes);
  w.put(std::vector<double>(s.ke_translational.begin(), s.ke_translational.end()));
  w.put(std::vector<double>(s.ke_rotational.begin(), s.ke_rotational.end()));
}

void get_sample(ByteReader& r, MixerSample& s) {
  const auto d = r.get<std::vector<double>>();
  const auto i = r.get<std::vector<std::int64_t>>();
  if (d.size() != 9 || i.size() != 16) throw std::invalid_argument("checkpoint: corrupt mixer sample");
  s.time = d[0], s.mixing_index = d[1], s.sac_percent = d[2], s.coated_fraction = d[3], s.damage_ratio = d[4];
  s.coordination_ratio = d[5], s.free_fraction = d[6], s.wall_work_J = d[7], s.stokes = d[8];
  auto n = [&](std::size_t k) { return static_cast<int>(i[k]); };
  s.step = i[0], s.n_drug = n(1), s.n_attached = n(2), s.n_direct = n(3), s.n_indirect = n(4);
  s.drug_drug = i[5], s.drug_carrier = i[6], s.fines_fines = i[7], s.fines_carrier = i[8], s.fines_drug = i[9];
  s.carrier_carrier = i[10], s.n_free_clusters = n(11), s.largest_free_cluster = n(12), s.n_dbscan_clusters = n(13);
  s.n_lumps = n(14), s.largest_lump = n(15);
  r.get(s.layer_counts);
  r.get(s.load);
  r.get(s.free_cluster_sizes);
  const auto kt = r.get<std::vector<double>>();
  const auto kr = r.get<std::vector<double>>();
  if (kt.size() != 4 || kr.size() != 4) throw std::invalid_argument("checkpoint: corrupt mixer sample");
  std::copy(kt.begin(), kt.end(), s.ke_translational.begin());
  std::copy(kr.begin(), kr.end(), s.ke_rotational.begin());
}

void put_frame(ByteWriter& w, const MixerFrame& f) {
  w.put(f.step);
  w.put(f.time);
  w.put(f.position);
  w.put(f.velocity);
  w.put(f.body_position);
  w.put(static_cast<std::uint64_t>(f.body_orientation.size()));
  for (const auto& q : f.body_orientation) w.put(q);
  w.put(f.wall_angle);
  w.put(f.wall_shift);
}

void get_frame(ByteReader& r, MixerFrame& f) {
  r.get(f.step);
  r.get(f.time);
  r.get(f.position);
  r.get(f.velocity);
  r.get(f.body_position);
  f.body_orientation.resize(r.get<std::uint64_t>());
  for (auto& q : f.body_orientation) r.get(q);
  r.get(f.wall_angle);
  r.get(f.wall_shift);
}

PairOverride gamma_override(int a, int b, double gamma) {
  PairOverride o;
  o.species_a = a;
  o.species_b = b;
  o.work_of_adhesion = gamma;
  return o;
}

}  // namespace

void validate_mixer(const MixerDef& d) {
  std::vector<std::string> errors;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) errors.push_back(what);
  };
  if (d.kind == MixerKind::Couette) {
    const CouetteCell& c = d.couette;
    need(c.inner_radius > 0.0, "couette.inner_radius must be > 0");
    need(c.outer_radius > c.inner_radius, "couette: the walls intersect: outer_radius must exceed inner_radius");
    need(c.height > 0.0, "couette.height must be > 0");
    need(c.angular_velocity > 0.0 && std::isfinite(c.angular_velocity), "couette.speed must be > 0");
    need(c.spin_up_time >= 0.0, "couette.spin_up_time must be >= 0");
  } else {
    const VibratingCell& v = d.vibrating;
    need(v.size.minCoeff() > 0.0, "vibrating.size must be > 0 on every axis");
    need(v.amplitude.minCoeff() >= 0.0 && v.frequency.minCoeff() >= 0.0,
         "vibrating: amplitudes and frequencies must be >= 0");
    need((v.amplitude.array() * v.frequency.array()).maxCoeff() > 0.0,
         "vibrating: at least one axis needs an amplitude and a frequency > 0");
  }
  need(d.n_carriers >= 2, "carrier.count must be >= 2 (the mixing index compares carriers)");
  need(d.carrier.radius > 0.0 && d.drug.radius > 0.0, "carrier and drug radii must be > 0");
  need(d.carrier_size_classes >= 1, "carrier.size_classes must be >= 1");
  need(d.carrier_radius_gsd >= 1.0, "carrier.radius_gsd must be >= 1");
  need(d.n_agglomerates >= 0 && d.n_free_drug >= 0 && d.n_fines >= 0, "counts must be >= 0");
  need(d.n_agglomerates == 0 || !d.agglomerates.empty(), "agglomerates are loaded but no agglomerate is given");
  for (const auto& a : d.agglomerates) need(!a.empty(), "an agglomerate template has no primaries");
  need(d.n_fines == 0 || d.fines.radius > 0.0, "fines.radius must be > 0");
  need(d.settle_time >= 0.0 && d.mix_time > 0.0, "settle_time must be >= 0 and mix_time > 0");
  need(d.sample_interval > 0.0 && d.sample_interval <= d.mix_time, "sample_interval must be in (0, mix_time]");
  need(d.snapshot_interval >= 0.0, "snapshot_interval must be >= 0");
  need(d.agglomerate_packing_fraction > 0.0 && d.agglomerate_packing_fraction < 0.75,
       "agglomerate packing fraction of the stand-in must be in (0, 0.74]");
  need(d.fill_attempts >= 1, "fill_attempts must be >= 1");
  need(d.speed_bin_edges.size() >= 2 && std::is_sorted(d.speed_bin_edges.begin(), d.speed_bin_edges.end()),
       "speed bins need at least two ascending edges");
  need(d.cluster_size_edges.size() >= 2 && std::is_sorted(d.cluster_size_edges.begin(), d.cluster_size_edges.end()),
       "cluster size bins need at least two ascending edges");
  for (const CarrierBody& b : d.bodies)
    need(!b.offsets.empty() && b.offsets.size() == b.radii.size() && b.mass > 0.0,
         "multisphere carrier '" + b.name + "' has no sub-spheres or no mass");
  if (errors.empty()) {
    // The solid volume against the cell: random filling cannot pass about 0.3 of it.
    const Cell cell = make_cell(d);
    double solid = 0.0;
    const double b_carrier = d.bodies.empty() ? d.carrier.radius : 0.0;
    for (int k = 0; k < d.n_carriers; ++k)
      solid += d.bodies.empty() ? sphere_volume(b_carrier) : sphere_volume(body_radius(d.bodies[uz(k) % d.bodies.size()]));
    for (int k = 0; k < d.n_agglomerates; ++k) {
      const auto& a = d.agglomerates[uz(k) % d.agglomerates.size()];
      solid += sphere_volume(template_radius(a, d.drug.radius));
    }
    solid += (d.n_free_drug * sphere_volume(d.drug.radius)) + d.n_fines * sphere_volume(d.fines.radius);
    if (solid > 0.3 * cell.volume) {
      std::ostringstream os;
      os.precision(4);
      os << "the cell is too small for its load: the bounding spheres of the load fill " << solid / cell.volume
         << " of the cell volume " << cell.volume << " m^3 (random filling places at most about 0.3)";
      errors.push_back(os.str());
    }
    double b_max = 0.0;
    for (const CarrierBody& b : d.bodies) b_max = std::max(b_max, body_radius(b));
    if (d.bodies.empty()) b_max = d.carrier.radius * std::pow(d.carrier_radius_gsd, 3.0);
    const double span = d.kind == MixerKind::Couette
                            ? std::min(d.couette.outer_radius - d.couette.inner_radius, d.couette.height)
                            : d.vibrating.size.minCoeff();
    if (2.0 * b_max >= span) errors.push_back("the cell is narrower than a carrier (its gap or height)");
  }
  if (!errors.empty()) {
    std::string all;
    for (const auto& e : errors) all += (all.empty() ? "" : "; ") + e;
    fail(all);
  }
}

MixerResult run_mixer(const MixerDef& d, const MixerProgress& progress, const MixerCheckpoints& checkpoints) {
  validate_mixer(d);
  const auto t0 = std::chrono::steady_clock::now();
  MixerResult res;
  const Cell cell = make_cell(d);

  // Species: carrier classes (or the bodies' material), drug, fines, the agglomerate stand-in.
  WorldDef wd;
  const bool spheres = d.bodies.empty();
  const int n_classes = spheres ? d.carrier_size_classes : 1;
  const std::vector<double> class_r =
      spheres ? size_class_radii(d.carrier.radius, d.carrier_radius_gsd, n_classes) : std::vector<double>{d.carrier.radius};
  for (int k = 0; k < n_classes; ++k) {
    Species s = d.carrier;
    s.name = n_classes > 1 ? "carrier_" + std::to_string(k) : "carrier";
    if (spheres) s.radius = class_r[uz(k)];
    wd.species.push_back(s);
  }
  const bool with_drug = !d.carrier_only && (d.n_agglomerates > 0 || d.n_free_drug > 0);
  const bool with_fines = !d.carrier_only && d.n_fines > 0;
  const bool with_stand_in = d.carrier_only && d.n_agglomerates > 0;
  int sp_drug = -1, sp_fines = -1, sp_stand = -1;
  if (with_drug || (with_stand_in && d.stand_in == AgglomerateStandIn::RigidClump)) {
    sp_drug = static_cast<int>(wd.species.size());
    Species s = d.drug;
    s.name = "drug";
    if (!with_drug) s.work_of_adhesion = 0.0;  // a clump's primaries: statistics only, no adhesion
    wd.species.push_back(s);
  }
  if (with_fines) {
    sp_fines = static_cast<int>(wd.species.size());
    Species s = d.fines;
    s.name = "fines";
    wd.species.push_back(s);
  }
  if (with_stand_in && d.stand_in == AgglomerateStandIn::EquivalentSphere) {
    sp_stand = static_cast<int>(wd.species.size());
    Species s = d.drug;
    s.name = "agglomerate";
    s.radius = stand_in_radius(d, d.agglomerates.front().size());
    s.density = d.agglomerate_packing_fraction * d.drug.density;
    s.work_of_adhesion = 0.0;  // collision statistics only: the stand-in does not stick
    wd.species.push_back(s);
  }
  // Cross pairs given in the config.
  for (int c = 0; c < n_classes; ++c) {
    if (sp_drug >= 0 && with_drug && d.gamma_drug_carrier)
      wd.pairs.push_back(gamma_override(c, sp_drug, *d.gamma_drug_carrier));
    if (sp_fines >= 0 && d.gamma_fines_carrier)
      wd.pairs.push_back(gamma_override(c, sp_fines, *d.gamma_fines_carrier));
  }
  if (sp_drug >= 0 && sp_fines >= 0 && d.gamma_fines_drug)
    wd.pairs.push_back(gamma_override(sp_drug, sp_fines, *d.gamma_fines_drug));
  wd.walls = cell.walls;
  wd.options.gravity = d.gravity;
  wd.options.dt = d.dt;
  wd.options.dt_fraction = d.dt_fraction;
  wd.options.skin = d.skin;
  wd.options.watch_shell = d.watch_shell;
  wd.options.threads = d.threads;
  wd.options.contact_events = true;
  for (int c = 0; c < n_classes; ++c) wd.options.event_species.push_back(c);
  World world(wd);
  res.dt = world.dt();
  res.rayleigh_time = world.rayleigh_time();

  // Filling: carriers first, then agglomerates, free drug and fines.
  double b_max = 0.0;
  for (const CarrierBody& b : d.bodies) b_max = std::max(b_max, body_radius(b));
  for (double r : class_r) b_max = std::max(b_max, spheres ? r : 0.0);
  Filler filler(d, b_max);
  SeededStream orient(d.seed, kOrientStream);
  MixerLayout& L = res.layout;
  auto tag = [&](int role, int carrier, int agg) {
    L.role.push_back(role);
    L.carrier_of.push_back(carrier);
    L.agglomerate_of.push_back(agg);
  };
  // Carrier k's size class: the classes in turn (equal-probability classes hold equal counts).
  for (int k = 0; k < d.n_carriers; ++k) {
    const std::string what = "carrier " + std::to_string(k);
    if (spheres) {
      const int cls = k % n_classes;
      const V3 x = filler.place(class_r[uz(cls)], what);
      world.add_sphere(SphereDef{.species = cls, .position = x});
      tag(static_cast<int>(Role::Carrier), k, -1);
      L.carrier_radius.push_back(class_r[uz(cls)]);
    } else {
      const std::size_t t = uz(k) % d.bodies.size();
      const CarrierBody& cb = d.bodies[t];
      BodyDef b = body_def(cb, 0, false);
      b.shape = static_cast<int>(t);
      b.position = filler.place(body_radius(cb), what + " ('" + cb.name + "')");
      b.orientation = orient.rotation();
      world.add_body(b);
      for (std::size_t s = 0; s < cb.radii.size(); ++s) tag(static_cast<int>(Role::Carrier), k, -1);
      L.carrier_radius.push_back(body_equivalent_radius(cb, d.carrier.density));
    }
  }
  std::vector<Clump> clumps;
  if (with_stand_in && d.stand_in == AgglomerateStandIn::RigidClump)
    for (const auto& a : d.agglomerates) clumps.push_back(make_clump(a, d.drug.radius, d.drug.density));
  for (int k = 0; k < d.n_agglomerates; ++k) {
    const auto& a = d.agglomerates[uz(k) % d.agglomerates.size()];
    const std::string what = "agglomerate " + std::to_string(k);
    if (with_stand_in && sp_stand >= 0) {
      const V3 x = filler.place(wd.species[uz(sp_stand)].radius, what);
      world.add_sphere(SphereDef{.species = sp_stand, .position = x});
      tag(static_cast<int>(Role::StandIn), -1, k);
      continue;
    }
    const V3 c = filler.place(template_radius(a, d.drug.radius), what);
    const Eigen::Quaterniond q = orient.rotation();
    if (with_stand_in) {
      const Clump& cl = clumps[uz(k) % clumps.size()];
      BodyDef b;
      b.species = sp_drug;
      b.offsets = cl.offsets;
      b.radii.assign(cl.offsets.size(), d.drug.radius);
      b.mass = cl.mass;
      b.principal_inertia = cl.inertia;
      b.position = c;
      b.orientation = q;
      b.shape = static_cast<int>(d.bodies.size() + uz(k) % clumps.size());
      world.add_body(b);
      for (std::size_t s = 0; s < cl.offsets.size(); ++s) tag(static_cast<int>(Role::StandIn), -1, k);
      continue;
    }
    for (const V3& p : a) {
      world.add_sphere(SphereDef{.species = sp_drug, .position = c + q * p});
      tag(static_cast<int>(Role::Drug), -1, k);
    }
  }
  if (with_drug)
    for (int k = 0; k < d.n_free_drug; ++k) {
      world.add_sphere(SphereDef{.species = sp_drug, .position = filler.place(d.drug.radius, "free drug " + std::to_string(k))});
      tag(static_cast<int>(Role::Drug), -1, -1);
    }
  if (with_fines)
    for (int k = 0; k < d.n_fines; ++k) {
      world.add_sphere(SphereDef{.species = sp_fines, .position = filler.place(d.fines.radius, "fines " + std::to_string(k))});
      tag(static_cast<int>(Role::Fines), -1, -1);
    }
  L.n_particles = static_cast<int>(world.n_particles());
  L.radius.assign(world.radii().begin(), world.radii().end());
  L.walls = cell.walls;
  L.drive_start_s = d.settle_time;
  res.fill_s = seconds_since(t0);

  // Settling with the walls at rest (their motion starts at settle_time).
  const auto t_settle = std::chrono::steady_clock::now();
  const auto chunk = [&](double interval) {
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(interval / world.dt())));
  };
  const std::int64_t settle_steps = static_cast<std::int64_t>(std::ceil(d.settle_time / world.dt() - 1e-9));
  const std::int64_t settle_chunk = std::max<std::int64_t>(1, settle_steps / 100);
  const bool resuming = !checkpoints.resume.empty();
  for (std::int64_t s = 0; !resuming && s < settle_steps; s += settle_chunk) {
    world.run(std::min(settle_chunk, settle_steps - s));
    if (progress) progress(0, world.time(), d.settle_time);
  }
  res.settled_kinetic_energy_J = world.kinetic_energy_translational() + world.kinetic_energy_rotational();
  res.settle_s = seconds_since(t_settle);

  // The drive.
  const auto t_drive = std::chrono::steady_clock::now();
  double t_start = world.time();
  world.clear_events();
  double work0 = 0.0;
  for (double w : world.wall_work()) work0 += w;
  const double w_contact =
      with_drug && d.drug.work_of_adhesion > 0.0
          ? contact_work_scale(d.drug.work_of_adhesion, 0.5 * d.drug.radius,
                               make_pair_material(d.drug.material, d.drug.material, d.drug.work_of_adhesion).E_star)
          : 0.0;
  std::int64_t c0 = 0;
  CollisionCounter counter(L, d.n_carriers, d.speed_bin_edges, d.cluster_size_edges,
                           d.agglomerates.empty() ? 0 : static_cast<int>(d.agglomerates.front().size()));
  auto sample = [&](bool first) {
    std::vector<IndexPair> touching;
    for (const ContactInfo& c : world.contacts(true)) touching.push_back(IndexPair{c.i, c.j});
    const std::vector<V3> pos(world.positions().begin(), world.positions().end());
    BlendInput in{pos, L.radius, L.role, L.carrier_of, touching, L.carrier_radius, d.drug.radius};
    Attachment att;
    MixerSample s = measure_blend(in, d.n_carriers, first ? 0 : c0, &att);
    if (first) {
      c0 = s.drug_drug;
      s.damage_ratio = 0.0;
      s.coordination_ratio = 1.0;
    }
    s.time = world.time() - t_start;
    s.step = world.step_count();
    // Kinetic energy by role (bodies once, by the role of their first sub-sphere).
    for (std::size_t p = 0; p < world.n_particles(); ++p) {
      if (world.body_of(static_cast<int>(p)) >= 0) continue;
      const double m = world.mass(static_cast<int>(p));
      const double r = world.radius(static_cast<int>(p));
      s.ke_translational[uz(L.role[p])] += 0.5 * m * world.velocity(static_cast<int>(p)).squaredNorm();
      s.ke_rotational[uz(L.role[p])] += 0.5 * 0.4 * m * r * r * world.omega(static_cast<int>(p)).squaredNorm();
    }
    for (std::size_t b = 0; b < world.n_bodies(); ++b) {
      const int role = L.role[uz(world.body_first(static_cast<int>(b)))];
      s.ke_translational[uz(role)] += translational_kinetic_energy(world.body_state(static_cast<int>(b)));
      s.ke_rotational[uz(role)] += rotational_kinetic_energy(world.body_state(static_cast<int>(b)));
    }
    double work = 0.0;
    for (double w : world.wall_work()) work += w;
    s.wall_work_J = work - work0;
    s.stokes = (c0 > 0 && w_contact > 0.0) ? s.wall_work_J / (static_cast<double>(c0) * w_contact) : 0.0;
    counter.set_clusters(att);
    res.samples.push_back(std::move(s));
  };
  auto frame = [&]() {
    MixerFrame f;
    f.step = world.step_count();
    f.time = world.time();
    f.position.assign(world.positions().begin(), world.positions().end());
    f.velocity.assign(world.velocities().begin(), world.velocities().end());
    for (std::size_t b = 0; b < world.n_bodies(); ++b) {
      f.body_position.push_back(world.body_state(static_cast<int>(b)).position);
      f.body_orientation.push_back(world.body_state(static_cast<int>(b)).orientation);
    }
    for (std::size_t w = 0; w < cell.walls.size(); ++w) {
      const WallState ws = world.wall_state_now(static_cast<int>(w));
      f.wall_angle.push_back(ws.angle);
      f.wall_shift.push_back(ws.centre - cell.walls[w].motion.rotation_centre);
    }
    res.frames.push_back(std::move(f));
  };
  const std::int64_t drive_steps = static_cast<std::int64_t>(std::ceil(d.mix_time / world.dt() - 1e-9));
  const std::int64_t sample_steps = chunk(d.sample_interval);
  const std::int64_t snap_steps = d.snapshot_interval > 0.0 ? chunk(d.snapshot_interval) : drive_steps;
  std::int64_t done = 0;
  // The run's identity in a checkpoint: a state from another definition is refused.
  const std::vector<double> identity{static_cast<double>(world.n_particles()), world.dt(), d.mix_time,
                                     d.sample_interval, d.snapshot_interval, static_cast<double>(d.seed)};
  if (resuming) {
    ByteReader r(checkpoints.resume);
    if (r.get<std::uint64_t>() != kCheckpointMagic) fail("the resume file is not a mixer checkpoint");
    if (r.get<std::vector<double>>() != identity)
      fail("the checkpoint belongs to another mixer definition (particles, time step, times or seed differ)");
    world.load_state(r.get<std::vector<std::uint8_t>>());
    r.get(done);
    r.get(t_start);
    r.get(work0);
    r.get(c0);
    r.get(res.settled_kinetic_energy_J);
    res.samples.resize(r.get<std::uint64_t>());
    for (MixerSample& x : res.samples) get_sample(r, x);
    res.frames.resize(r.get<std::uint64_t>());
    for (MixerFrame& f : res.frames) get_frame(r, f);
    counter.load(r);
    if (!r.done()) fail("the checkpoint has trailing bytes");
  } else {
    sample(true);
    frame();
  }
  auto last_checkpoint = std::chrono::steady_clock::now();
  int samples_since = 0;
  auto checkpoint = [&]() {
    ByteWriter w;
    w.put(kCheckpointMagic);
    w.put(identity);
    w.put(world.save_state());
    w.put(done);
    w.put(t_start);
    w.put(work0);
    w.put(c0);
    w.put(res.settled_kinetic_energy_J);
    w.put(static_cast<std::uint64_t>(res.samples.size()));
    for (const MixerSample& x : res.samples) put_sample(w, x);
    w.put(static_cast<std::uint64_t>(res.frames.size()));
    for (const MixerFrame& f : res.frames) put_frame(w, f);
    counter.save(w);
    checkpoints.write(w.bytes());
    last_checkpoint = std::chrono::steady_clock::now();
    samples_since = 0;
  };
  while (done < drive_steps) {
    const std::int64_t next_sample = (done / sample_steps + 1) * sample_steps;
    const std::int64_t next_snap = (done / snap_steps + 1) * snap_steps;
    const std::int64_t to = std::min({next_sample, next_snap, drive_steps});
    world.run(to - done);
    done = to;
    counter.count(world.events());
    world.clear_events();
    const bool sampled = done % sample_steps == 0 || done == drive_steps;
    // The end of the drive is always sampled; a regular sample only a few steps before it (the
    // drive is not a whole number of intervals by a step or two) gives way to it.
    const std::int64_t near = std::max<std::int64_t>(1, sample_steps / 100);
    if (sampled && done % sample_steps != 0 && res.samples.size() > 1 &&
        world.step_count() - res.samples.back().step < near)
      res.samples.pop_back();
    if (sampled) sample(false);
    const bool snap = done % snap_steps == 0 || done == drive_steps;
    if (snap && done % snap_steps != 0 && res.frames.size() > 1 && world.step_count() - res.frames.back().step < near)
      res.frames.pop_back();
    if (snap) frame();
    if (progress) progress(1, world.time() - t_start, d.mix_time);
    if (sampled && done < drive_steps && checkpoints.write) {
      ++samples_since;
      if ((checkpoints.every_samples > 0 && samples_since >= checkpoints.every_samples) ||
          (checkpoints.every_wall_s > 0.0 && seconds_since(last_checkpoint) >= checkpoints.every_wall_s))
        checkpoint();
    }
  }
  res.drive_s = seconds_since(t_drive);
  res.stats = counter.finish(world.time() - t_start, d.carrier_only ? "carrier-only" : "full");
  res.steps = world.step_count();
  res.particle_steps_per_s = world.stats().particle_steps_per_second();
  res.lambda = with_drug && d.gamma_drug_carrier.value_or(std::sqrt(d.drug.work_of_adhesion * d.carrier.work_of_adhesion)) > 0.0
                   ? d.drug.work_of_adhesion /
                         d.gamma_drug_carrier.value_or(std::sqrt(d.drug.work_of_adhesion * d.carrier.work_of_adhesion))
                   : 0.0;
  res.st = res.samples.back().stokes;
  res.regime = with_drug ? classify_regime(res.samples, res.lambda) : "";
  if (with_drug) res.plateau = find_plateau(res.samples);
  return res;
}

}  // namespace admix::dem
