// SPDX-License-Identifier: MIT
// Breakage against the collision number Delta = rho D^(5/3) E^(2/3) V^2 / Gamma^(5/3)
// (Moreno-Atanasio and Ghadiri, Chem. Eng. Sci. 61 (2006) 2476; D the primary diameter, E Young's
// modulus, Gamma the work of adhesion): one material (5 um primaries, rho 1500 kg/m^3, E 100 MPa,
// nu 0.3, e 0.5, mu_s 0.5, mu_r 0.05, Gamma 0.02 J/m^2, so Delta = 320.6 V^2 with V in m/s), the
// speed chosen for each Delta; a dense agglomerate (random gas pulled until steady) and a loose
// one (ballistic aggregate compacted to packing 0.35), against a 100 um carrier sphere and
// against a wall (a frozen sphere of 5 mm: R* is the primary's own to 0.1 %), both with the
// primaries' material and Gamma. Per (structure, target, Delta), over the directions, the means of:
//   dr_net     admix's damage ratio (C_0 - C) / C_0, C counting every attached contact at the
//              end, those the impact made included (negative under compaction);
//   dr_broken  the broken fraction of the initial contacts: the initial pairs apart by more than
//              delta_C at the end (Thornton, Yin and Adams 1996 count damage this way: broken
//              contacts over initial contacts, new ones not subtracted);
//   capture, largest fragment N_frag / N_0.
// Output: one CSV line per row on stdout (header first).
// Usage: delta_scan [-e RESTITUTION] [-s SLIDING_FRICTION] [-r ROLLING_FRICTION] N_PRIMARIES
//        N_DIRECTIONS DELTA...   (defaults 0.5, 0.5, 0.05; one thread per impact, OpenMP over impacts)
#include "dem_micro/scenes/agglomerate.hpp"
#include "dem_micro/scenes/impact.hpp"
#include "dem_micro/scenes/metrics.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace admix::dem;

namespace {

Species primary(double restitution, double sliding, double rolling) {
  Species s;
  s.name = "drug";
  s.radius = 2.5e-6;
  s.density = 1500.0;
  s.material = Material{.youngs_modulus = 1e8, .poisson_ratio = 0.3, .restitution = restitution,
                        .sliding_friction = sliding};
  s.material.rolling_friction = rolling;
  s.work_of_adhesion = 0.02;
  return s;
}

double delta_of(const Species& p, double v) {
  return collision_number(p.density, 2.0 * p.radius, p.material.youngs_modulus, v, p.work_of_adhesion);
}

}  // namespace

int main(int argc, char** argv) {
  double restitution = 0.5, sliding = 0.5, rolling = 0.05;
  int a = 1;
  for (; a + 1 < argc && argv[a][0] == '-'; a += 2) {
    const std::string flag = argv[a];
    const double v = std::atof(argv[a + 1]);
    if (flag == "-e") restitution = v;
    else if (flag == "-s") sliding = v;
    else if (flag == "-r") rolling = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[a]);
      return 2;
    }
  }
  if (argc - a < 3) {
    std::fprintf(stderr, "usage: %s [-e RESTITUTION] [-s SLIDING] [-r ROLLING] N_PRIMARIES N_DIRECTIONS DELTA...\n", argv[0]);
    return 2;
  }
  const int n = std::atoi(argv[a]);
  const int n_dir = std::atoi(argv[a + 1]);
  std::vector<double> deltas;
  for (int k = a + 2; k < argc; ++k) deltas.push_back(std::atof(argv[k]));
  const Species p = primary(restitution, sliding, rolling);
  std::fprintf(stderr, "restitution %.3g, sliding friction %.3g, rolling friction %.3g\n", restitution, sliding, rolling);
  const double per_v2 = delta_of(p, 1.0);

  struct Structure {
    const char* name;
    AgglomerateDef def;
  };
  std::vector<Structure> structures(2);
  structures[0].name = "dense";
  structures[0].def.primary = p;
  structures[0].def.n_primaries = n;
  structures[0].def.seed = 7;
  structures[1].name = "loose";
  structures[1].def = structures[0].def;
  structures[1].def.placement = AgglomeratePlacement::Ballistic;
  structures[1].def.target_packing_fraction = 0.35;

  std::printf("structure,packing_fraction,coordination,target,delta,speed_m_s,dr_net,dr_broken,capture,largest_fragment,impacts\n");
  for (const Structure& st : structures) {
    const Agglomerate agg = build_agglomerate(st.def);
    std::fprintf(stderr, "%s: %d primaries, packing %.3f, Z %.2f, R_g %.3g m, %zu contacts\n", st.name, agg.n_particles,
                 agg.packing_fraction, agg.coordination_number, agg.radius_of_gyration_m, agg.contacts.size());
    for (const char* target : {"carrier_100um", "wall"}) {
      ImpactDef d;
      d.target = p;
      d.target.name = target;
      d.target.radius = std::string(target) == "wall" ? 5e-3 : 50e-6;
      d.n_directions = n_dir;
      d.master_seed = 2026;
      d.threads = 0;
      d.max_steps = 200000;
      d.speeds.clear();
      for (double dl : deltas) d.speeds.push_back(std::sqrt(dl / per_v2));
      d.snapshot_interval = 1 << 30;  // only the first and the last frame
      d.snapshot_impacts = impact_count(d);
      const ImpactSweep s = run_impact_sweep(agg, d);
      // delta_C of a primary pair, for the broken-contact count.
      WorldDef wd;
      wd.species = {p};
      World probe(wd);
      probe.add_sphere(SphereDef{.position = Eigen::Vector3d::Zero()});
      probe.add_sphere(SphereDef{.position = Eigen::Vector3d(2 * p.radius, 0, 0)});
      const double delta_c = probe.jkr_scale(0, 1).delta_C;
      for (std::size_t si = 0; si < d.speeds.size(); ++si) {
        double net = 0, broken = 0, cap = 0, lf = 0;
        int count = 0;
        for (const ImpactOutcome& o : s.impacts) {
          if (o.speed_index != static_cast<int>(si)) continue;
          const auto& last = o.snapshots.back().position;
          int b = 0;
          for (const IndexPair& c : agg.contacts) {
            const double gap = (last[static_cast<std::size_t>(c.i)] - last[static_cast<std::size_t>(c.j)]).norm() -
                               agg.radii[static_cast<std::size_t>(c.i)] - agg.radii[static_cast<std::size_t>(c.j)];
            b += gap > delta_c ? 1 : 0;
          }
          net += o.record.damage_ratio;
          broken += static_cast<double>(b) / static_cast<double>(agg.contacts.size());
          cap += o.record.capture_ratio;
          lf += o.record.largest_fragment_fraction;
          ++count;
        }
        std::printf("%s,%.4f,%.3f,%s,%.4g,%.4f,%.4f,%.4f,%.4f,%.4f,%d\n", st.name, agg.packing_fraction,
                    agg.coordination_number, target, deltas[si], d.speeds[si], net / count, broken / count, cap / count,
                    lf / count, count);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
