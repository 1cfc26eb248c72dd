// SPDX-License-Identifier: MIT
// The mixer's species, world definition and seeded filling (mixer_load.hpp).
#include "dem_micro/scenes/mixer_load.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <unordered_map>

namespace admix::dem::mixer {
namespace {

using V3 = Eigen::Vector3d;

constexpr std::uint64_t kFillStream = 0x6d697866ULL;    // "mixf"
constexpr std::uint64_t kOrientStream = 0x6d69786fULL;  // "mixo"

// Random sequential addition of bounding spheres with a uniform hash grid (cell = the largest
// bounding diameter): each object gets fill_attempts tries.
class Filler {
 public:
  Filler(const MixerDef& d, double cell_volume, double b_max)
      : def_(d), cell_volume_(cell_volume), cell_(2.0 * b_max), rng_(d.seed, kFillStream) {}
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
       << placed_volume_ / cell_volume_ << "); enlarge the cell or load less";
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
  double cell_volume_;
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

PairOverride gamma_override(int a, int b, double gamma) {
  PairOverride o;
  o.species_a = a;
  o.species_b = b;
  o.work_of_adhesion = gamma;
  return o;
}

}  // namespace

Load mixer_load(const MixerDef& d) {
  // Species: carrier classes (or the bodies' material), drug, fines, the agglomerate stand-in.
  Load l;
  l.spheres = d.bodies.empty();
  l.n_classes = l.spheres ? d.carrier_size_classes : 1;
  l.class_radius = l.spheres ? size_class_radii(d.carrier.radius, d.carrier_radius_gsd, l.n_classes)
                             : std::vector<double>{d.carrier.radius};
  for (int k = 0; k < l.n_classes; ++k) {
    Species s = d.carrier;
    s.name = l.n_classes > 1 ? "carrier_" + std::to_string(k) : "carrier";
    if (l.spheres) s.radius = l.class_radius[uz(k)];
    l.species.push_back(s);
  }
  l.with_drug = !d.carrier_only && (d.n_agglomerates > 0 || d.n_free_drug > 0);
  l.with_fines = !d.carrier_only && d.n_fines > 0;
  l.with_stand_in = d.carrier_only && d.n_agglomerates > 0;
  if (l.with_drug || (l.with_stand_in && d.stand_in == AgglomerateStandIn::RigidClump)) {
    l.sp_drug = static_cast<int>(l.species.size());
    Species s = d.drug;
    s.name = "drug";
    if (!l.with_drug) s.work_of_adhesion = 0.0;  // a clump's primaries: statistics only, no adhesion
    l.species.push_back(s);
  }
  if (l.with_fines) {
    l.sp_fines = static_cast<int>(l.species.size());
    Species s = d.fines;
    s.name = "fines";
    l.species.push_back(s);
  }
  if (l.with_stand_in && d.stand_in == AgglomerateStandIn::EquivalentSphere) {
    l.sp_stand = static_cast<int>(l.species.size());
    Species s = d.drug;
    s.name = "agglomerate";
    s.radius = stand_in_radius(d, d.agglomerates.front().size());
    s.density = d.agglomerate_packing_fraction * d.drug.density;
    s.work_of_adhesion = 0.0;  // collision statistics only: the stand-in does not stick
    l.species.push_back(s);
  }
  // Cross pairs given in the config.
  for (int c = 0; c < l.n_classes; ++c) {
    if (l.sp_drug >= 0 && l.with_drug && d.gamma_drug_carrier)
      l.pairs.push_back(gamma_override(c, l.sp_drug, *d.gamma_drug_carrier));
    if (l.sp_fines >= 0 && d.gamma_fines_carrier)
      l.pairs.push_back(gamma_override(c, l.sp_fines, *d.gamma_fines_carrier));
  }
  if (l.sp_drug >= 0 && l.sp_fines >= 0 && d.gamma_fines_drug)
    l.pairs.push_back(gamma_override(l.sp_drug, l.sp_fines, *d.gamma_fines_drug));
  return l;
}

WorldDef mixer_world_def(const MixerDef& d, const Load& load, const Cell& cell) {
  WorldDef wd;
  wd.species = load.species;
  wd.pairs = load.pairs;
  wd.walls = cell.walls;
  wd.options.gravity = d.gravity;
  wd.options.dt = d.dt;
  wd.options.dt_fraction = d.dt_fraction;
  wd.options.skin = d.skin;
  wd.options.watch_shell = d.watch_shell;
  wd.options.threads = d.threads;
  wd.options.contact_events = true;
  for (int c = 0; c < load.n_classes; ++c) wd.options.event_species.push_back(c);
  return wd;
}

MixerLayout fill_mixer(const MixerDef& d, const Load& load, const Cell& cell, World& world) {
  double b_max = 0.0;
  for (const CarrierBody& b : d.bodies) b_max = std::max(b_max, body_radius(b));
  for (double r : load.class_radius) b_max = std::max(b_max, load.spheres ? r : 0.0);
  Filler filler(d, cell.volume, b_max);
  SeededStream orient(d.seed, kOrientStream);
  MixerLayout L;
  auto tag = [&](int role, int carrier, int agg) {
    L.role.push_back(role);
    L.carrier_of.push_back(carrier);
    L.agglomerate_of.push_back(agg);
  };
  // Carrier k's size class: the classes in turn (equal-probability classes hold equal counts).
  for (int k = 0; k < d.n_carriers; ++k) {
    const std::string what = "carrier " + std::to_string(k);
    if (load.spheres) {
      const int cls = k % load.n_classes;
      const V3 x = filler.place(load.class_radius[uz(cls)], what);
      world.add_sphere(SphereDef{.species = cls, .position = x});
      tag(static_cast<int>(Role::Carrier), k, -1);
      L.carrier_radius.push_back(load.class_radius[uz(cls)]);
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
  const bool clump_stand_ins = load.with_stand_in && d.stand_in == AgglomerateStandIn::RigidClump;
  std::vector<Clump> clumps;
  if (clump_stand_ins)
    for (const auto& a : d.agglomerates) clumps.push_back(make_clump(a, d.drug.radius, d.drug.density));
  for (int k = 0; k < d.n_agglomerates; ++k) {
    const auto& a = d.agglomerates[uz(k) % d.agglomerates.size()];
    const std::string what = "agglomerate " + std::to_string(k);
    if (load.with_stand_in && load.sp_stand >= 0) {
      const V3 x = filler.place(load.species[uz(load.sp_stand)].radius, what);
      world.add_sphere(SphereDef{.species = load.sp_stand, .position = x});
      tag(static_cast<int>(Role::StandIn), -1, k);
      continue;
    }
    const V3 c = filler.place(template_radius(a, d.drug.radius), what);
    const Eigen::Quaterniond q = orient.rotation();
    if (load.with_stand_in) {
      const Clump& cl = clumps[uz(k) % clumps.size()];
      BodyDef b;
      b.species = load.sp_drug;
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
      world.add_sphere(SphereDef{.species = load.sp_drug, .position = c + q * p});
      tag(static_cast<int>(Role::Drug), -1, k);
    }
  }
  if (load.with_drug)
    for (int k = 0; k < d.n_free_drug; ++k) {
      world.add_sphere(
          SphereDef{.species = load.sp_drug, .position = filler.place(d.drug.radius, "free drug " + std::to_string(k))});
      tag(static_cast<int>(Role::Drug), -1, -1);
    }
  if (load.with_fines)
    for (int k = 0; k < d.n_fines; ++k) {
      world.add_sphere(
          SphereDef{.species = load.sp_fines, .position = filler.place(d.fines.radius, "fines " + std::to_string(k))});
      tag(static_cast<int>(Role::Fines), -1, -1);
    }
  L.n_particles = static_cast<int>(world.n_particles());
  L.radius.assign(world.radii().begin(), world.radii().end());
  L.walls = cell.walls;
  L.drive_start_s = d.settle_time;
  return L;
}

}  // namespace admix::dem::mixer
