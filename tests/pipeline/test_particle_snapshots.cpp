// SPDX-License-Identifier: MIT
// H5MD particle snapshots round trip, and the ParaView export writes one .vtp per frame.
#include "pipeline/io/particle_snapshots.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace admix::pipeline::io;
namespace fs = std::filesystem;

TEST(ParticleSnapshots, RoundTripAndVtkExport) {
  const fs::path dir = fs::path(ADMIX_BINARY_DIR) / "test_scratch" / "snapshots";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path f = dir / "run.h5";
  {
    H5Writer w(f);
    for (int k = 0; k < 3; ++k) {
      ParticleFrame fr;
      fr.step = 100 * k;
      fr.time = 1e-6 * k;
      fr.position = {0, 0, 1.0 * k, 1, 2, 3};
      fr.velocity = {0, 0, 1, 0, 0, -1};
      fr.radius = {2.5e-6, 5e-5};
      fr.species = {0, 1};
      fr.id = {7, 8};
      append_particle_frame(w, "all", fr);
    }
    w.write("/carriers/c0/mesh/vertices", std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, {4, 3});
    w.write("/carriers/c0/mesh/triangles", std::vector<std::int64_t>{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}, {4, 3});
    w.commit();
  }
  const H5Reader r(f);
  const auto frames = read_particle_frames(r, "all");
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[2].step, 200);
  EXPECT_DOUBLE_EQ(frames[2].time, 2e-6);
  EXPECT_DOUBLE_EQ(frames[2].position[2], 2.0);
  EXPECT_EQ(frames[1].id, (std::vector<std::int64_t>{7, 8}));
  EXPECT_DOUBLE_EQ(frames[0].velocity[5], -1.0);

  const VtkExport e = export_vtk(f, dir / "vtk");
  EXPECT_EQ(e.frames, 3);
  EXPECT_EQ(e.meshes, 1);
  ASSERT_EQ(e.files.size(), 5u);
  std::ifstream pvd(e.files.front());
  std::stringstream ss;
  ss << pvd.rdbuf();
  EXPECT_NE(ss.str().find("run_all_00002.vtp"), std::string::npos);
  EXPECT_NE(ss.str().find("part=\"1\""), std::string::npos);
  std::ifstream vtp(dir / "vtk" / "run_all_00001.vtp");
  std::stringstream sv;
  sv << vtp.rdbuf();
  EXPECT_NE(sv.str().find("NumberOfPoints=\"2\""), std::string::npos);
  EXPECT_NE(sv.str().find("Name=\"velocity\""), std::string::npos);
}
