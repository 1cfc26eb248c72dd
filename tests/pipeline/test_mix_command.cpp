// SPDX-License-Identifier: MIT
// `admix mix` end to end on configs/mix/couette_small.toml shrunk by --set: the JSON keys, the
// H5MD time series with units, the collision statistics and the cell's walls in the result; a run
// killed with SIGKILL after a checkpoint and resumed with --resume ends in the same series and
// particle state as an uninterrupted run; bad input (intersecting walls, a speed of zero, an
// unknown species pair, a carrier set that does not exist, a checkpoint of another config) exits 2
// and writes nothing.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "command_support.hpp"
#include "pipeline/commands/registry.hpp"
#include "pipeline/io/collision_stats_io.hpp"
#include "pipeline/io/h5.hpp"
#include "pipeline/io/particle_snapshots.hpp"

namespace admix::pipeline {
namespace {

namespace fs = std::filesystem;
using test_support::json_number;

fs::path scratch(const std::string& name) { return test_support::scratch_file("mix_command", name); }
const fs::path kConfig = fs::path(ADMIX_SOURCE_DIR) / "configs" / "mix" / "couette_small.toml";

// 8 carriers and 4 agglomerates of 8 primaries in a small cell at 400 rpm: about a second per run.
std::vector<std::string> small(std::vector<std::string> more = {}) {
  std::vector<std::string> o{"couette.inner_radius=\"0.3 mm\"", "couette.outer_radius=\"0.42 mm\"",
                             "couette.height=\"0.2 mm\"",       "carrier.count=8",
                             "load.agglomerates=4",             "agglomerate.n_primaries=8",
                             "agglomerate.dt_fraction=0.05",    "mixer.settle_time=\"0.5 ms\"",
                             "mixer.mix_time=\"2 ms\"",         "mixer.sample_interval=\"0.25 ms\"",
                             "mixer.snapshot_interval=\"1 ms\"", "couette.spin_up_time=\"0.2 ms\"",
                             "couette.speed=\"400 rpm\""};
  o.insert(o.end(), more.begin(), more.end());
  return o;
}

int run_cli_args(std::vector<std::string> args) {
  args.insert(args.begin(), "admix");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return run_cli(static_cast<int>(argv.size()), argv.data());
}

std::vector<std::string> cli(const std::string& verb, const fs::path& out, const std::vector<std::string>& sets) {
  std::vector<std::string> a{verb, kConfig.string(), "-o", out.string(), "--quiet", "--threads", "1"};
  for (const auto& s : sets) a.insert(a.end(), {"--set", s});
  return a;
}

TEST(MixCommand, SmallCouetteWritesSeriesStatsAndJson) {
  const fs::path out = scratch("small.h5");
  const std::string json = test_support::run_json(make_mix_command(), kConfig, out, small(), 1);
  EXPECT_EQ(json_number(json, "n_carriers"), 8.0);
  EXPECT_EQ(json_number(json, "n_drug"), 32.0);
  EXPECT_NEAR(json_number(json, "duration_s"), 2e-3, 1e-7);
  for (const char* k : {"final_mixing_index", "final_sac_percent", "final_damage_ratio", "final_free_fraction",
                        "carrier_collision_rate_hz", "agglomerate_impact_rate_hz", "particle_steps_per_s"})
    EXPECT_TRUE(std::isfinite(json_number(json, k))) << k;
  EXPECT_NE(json.find("\"regime\": \""), std::string::npos) << json;
  EXPECT_NE(json.find("\"output\": \""), std::string::npos) << json;
  EXPECT_GT(json_number(json, "particle_steps_per_s"), 0.0);

  io::H5Reader r(out);
  for (const char* name : {"mixing_index", "sac_percent", "free_fraction", "damage_ratio", "wall_work"}) {
    const std::string g = std::string("/observables/mix/") + name;
    ASSERT_TRUE(r.exists(g + "/value")) << g;
    EXPECT_EQ(r.dims(g + "/value"), (std::vector<std::size_t>{9})) << g;  // t = 0, 0.25 ... 2 ms
    EXPECT_EQ(r.dims(g + "/time"), (std::vector<std::size_t>{9})) << g;
    EXPECT_EQ(r.attribute_string(g + "/time", "unit"), "s");
  }
  EXPECT_EQ(r.attribute_string("/observables/mix/wall_work/value", "unit"), "J");
  const auto m = r.read_doubles("/observables/mix/mixing_index/value");
  EXPECT_NEAR(m.back(), json_number(json, "final_mixing_index"), 1e-12);
  // The plateau verdict: in the JSON and the summary alike, dated at one of the sample times.
  EXPECT_TRUE(json.find("\"plateau_reached\": true") != std::string::npos ||
              json.find("\"plateau_reached\": false") != std::string::npos)
      << json;
  const double since = json_number(json, "plateau_since_s");
  EXPECT_DOUBLE_EQ(r.read_doubles("/mix/summary/plateau_since_s").front(), since);
  const auto times = r.read_doubles("/observables/mix/mixing_index/time");
  EXPECT_TRUE(std::any_of(times.begin(), times.end(), [&](double t) { return t == since; })) << since;
  EXPECT_TRUE(r.exists("/observables/mix/collision_stats/by_class/carrier-wall/probability"));
  EXPECT_EQ(r.attribute_string("/observables/mix/collision_stats", "mode"), "full");
  // What admix pbm reads back ([collision_stats] file) is what the run counted.
  const records::CollisionStats st = io::read_collision_stats(out);
  EXPECT_EQ(st.n_carriers, 8);
  EXPECT_DOUBLE_EQ(st.carrier_carrier_rate_per_s, json_number(json, "carrier_collision_rate_hz"));
  EXPECT_DOUBLE_EQ(st.agglomerate_carrier_rate_per_s, json_number(json, "agglomerate_impact_rate_hz"));
  EXPECT_EQ(st.speed_by_class.size(), 3u);
  EXPECT_EQ(r.children("/mix/walls").size(), 4u);
  EXPECT_EQ(r.read_string("/mix/walls/0/kind"), "cylinder_outside");
  // Frames at the start of the drive, at 1 ms and at 2 ms.
  EXPECT_EQ(r.dims("/particles/mix/position/value")[0], 3u);

  // ParaView: the particles and the four walls at each frame, the inner cylinder turned by the
  // angle the run recorded.
  const fs::path vtk = scratch("small_vtk");
  fs::remove_all(vtk);
  const io::VtkExport e = io::export_vtk(out, vtk);
  EXPECT_EQ(e.frames, 3 + 1);  // the mixer's three and the stored agglomerate's one
  EXPECT_EQ(e.meshes, 12);
  const auto motion = r.read_doubles("/mix/wall_motion");  // [frame, wall, (angle, shift)]
  const double angle = motion[(2 * 4 + 0) * 4];
  // Spin-up 0.2 ms then 2 ms of drive at omega: angle = omega (t - T / 2).
  const double omega = 400.0 * 2.0 * 3.14159265358979323846 / 60.0;
  EXPECT_NEAR(angle, omega * (2e-3 - 0.1e-3), 1e-3 * omega * 2e-3);
  EXPECT_TRUE(fs::exists(vtk / "small_wall_inner_00002.vtp"));
  EXPECT_TRUE(fs::exists(vtk / "small_wall_bottom_00000.vtp"));
}

TEST(MixCommand, MultisphereCarriersOfASetArePosedForParaView) {
  const fs::path out = scratch("bodies.h5");
  const fs::path set = test_support::two_carriers_config(scratch("set.toml"), false);
  const std::string json = test_support::run_json(
      make_mix_command(), kConfig, out,
      small({"carrier.set=\"" + set.string() + "\"", "carrier.count=4", "load.agglomerates=2",
             "mixer.mix_time=\"0.5 ms\"", "mixer.snapshot_interval=\"0.25 ms\""}),
      1);
  EXPECT_EQ(json_number(json, "n_carriers"), 4.0);
  io::H5Reader r(out);
  EXPECT_EQ(r.children("/mix/carrier_meshes").size(), 2u);
  EXPECT_EQ(r.read_ints("/mix/body_shape"), (std::vector<std::int64_t>{0, 1, 0, 1}));
  const fs::path vtk = scratch("bodies_vtk");
  fs::remove_all(vtk);
  const io::VtkExport e = io::export_vtk(out, vtk);
  // Frames at 0, 0.25 and 0.5 ms: walls 4 x 3, carriers 3 (one file per frame).
  EXPECT_EQ(e.meshes, 12 + 3);
  EXPECT_TRUE(fs::exists(vtk / "bodies_carriers_00002.vtp"));
}

TEST(MixCommand, KilledRunResumesToTheSameResult) {
  const fs::path straight = scratch("straight.h5");
  test_support::run_json(make_mix_command(), kConfig, straight, small(), 1);

  const fs::path killed = scratch("killed.h5");
  const fs::path ckpt = scratch("killed.ckpt");
  fs::remove(killed);
  fs::remove(ckpt);
  const auto sets = small({"mixer.checkpoint_every=1", "mixer.checkpoint_file=\"" + ckpt.string() + "\""});
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(run_cli_args(cli("mix", killed, sets)));
  // Kill it as soon as its second checkpoint is there (the first one is then overwritten whole).
  const auto t0 = std::chrono::steady_clock::now();
  int seen = 0;
  fs::file_time_type last{};
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    std::error_code ec;
    const auto t = fs::last_write_time(ckpt, ec);
    if (!ec && t != last) {
      last = t;
      if (++seen == 2) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed; make it longer";
  ASSERT_TRUE(fs::exists(ckpt));
  EXPECT_FALSE(fs::exists(killed));  // nothing half-written under the result's name

  std::vector<std::string> resume = cli("mix", killed, sets);
  resume.insert(resume.end(), {"--resume", ckpt.string()});
  ASSERT_EQ(run_cli_args(resume), 0);
  EXPECT_FALSE(fs::exists(ckpt));  // removed once the run is complete

  io::H5Reader a(straight), b(killed);
  for (const char* name : {"mixing_index", "damage_ratio", "wall_work", "ke_translational_carrier",
                           "contacts_drug_drug"}) {
    const std::string p = std::string("/observables/mix/") + name + "/value";
    EXPECT_EQ(a.read_doubles(p), b.read_doubles(p)) << p;
  }
  EXPECT_EQ(a.read_doubles("/particles/mix/position/value"), b.read_doubles("/particles/mix/position/value"));
  EXPECT_EQ(a.read_doubles("/particles/mix/velocity/value"), b.read_doubles("/particles/mix/velocity/value"));
  EXPECT_EQ(a.read_doubles("/observables/mix/collision_stats/by_class/carrier-wall/probability"),
            b.read_doubles("/observables/mix/collision_stats/by_class/carrier-wall/probability"));

  // A checkpoint of another config is refused.
  const auto other = small({"mixer.seed=9", "mixer.checkpoint_every=1", "mixer.checkpoint_file=\"" + ckpt.string() + "\""});
  const pid_t again = fork();
  ASSERT_GE(again, 0);
  if (again == 0) _exit(run_cli_args(cli("mix", scratch("again.h5"), sets)));
  // Let it write a checkpoint, then stop it and try the checkpoint with the other seed.
  for (int k = 0; k < 60000 && !fs::exists(ckpt); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(again, SIGKILL);
  waitpid(again, &status, 0);
  ASSERT_TRUE(fs::exists(ckpt));
  const fs::path wrong = scratch("wrong.h5");
  fs::remove(wrong);
  std::vector<std::string> bad = cli("mix", wrong, other);
  bad.insert(bad.end(), {"--resume", ckpt.string()});
  EXPECT_EQ(run_cli_args(bad), 2);
  EXPECT_FALSE(fs::exists(wrong));
}

TEST(MixCommand, BadInputExitsTwoAndWritesNothing) {
  const fs::path out = scratch("bad.h5");
  fs::remove(out);
  for (const auto& set : std::vector<std::vector<std::string>>{
           {"couette.outer_radius=\"0.2 mm\""},
           {"couette.speed=0"},
           {"work_of_adhesion.drug_wall=0.01"},
           {"carrier.set=\"/nonexistent/carriers.h5\""},
           {"carrier.count=5000"},
       }) {
    EXPECT_EQ(run_cli_args(cli("mix", out, small(set))), 2) << set[0];
    EXPECT_FALSE(fs::exists(out)) << set[0];
  }
}

}  // namespace
}  // namespace admix::pipeline
