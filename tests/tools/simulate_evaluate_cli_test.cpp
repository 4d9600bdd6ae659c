// The README's simulate -> reconstruct -> evaluate job through the `umbra` executable.
#include <gtest/gtest.h>

#include "core/json_io.h"
#include "core/mesh_io.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

TEST(SimulateEvaluateCli, SceneOutIsTheGroundTruthEvaluateScores) {
  testing::TempDir dir;
  const auto sim = testing::RunUmbra({"simulate",       "--scene",
                                      "builtin:S",      "--confocal",
                                      "--grid",         "32x32",
                                      "--wall-size",    "1",
                                      "--bins",         "512",
                                      "--bin-width-ps", "16",
                                      "--photons",      "1e4",
                                      "--seed",         "3",
                                      "--out",          dir.file("s.h5"),
                                      "--scene-out",    dir.file("truth.ply")});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  auto truth = ReadMesh(dir.file("truth.ply"));
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  Eigen::Vector3d lo, hi;
  truth->bounding_box(&lo, &hi);
  EXPECT_NEAR(0.5 * (lo.z() + hi.z()), 0.5, 0.05);  // placed at the default depth

  const auto recon = testing::RunUmbra(
      {"reconstruct", "--method", "phasor", "--in", dir.file("s.h5"), "--out", dir.file("r")});
  ASSERT_EQ(recon.exit_code, 0) << recon.err;
  const auto eval = testing::RunUmbra(
      {"evaluate", "--recon", dir.file("r"), "--truth", dir.file("truth.ply"), "--out", dir.file("m.json")});
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  auto m = ReadJsonFile(dir.file("m.json"));
  ASSERT_TRUE(m.ok());
  EXPECT_GE((*m)["coverage"].get<double>(), 0.8) << m->dump();
}

TEST(SimulateEvaluateCli, UnwritableSceneOutLeavesNoCapture) {
  testing::TempDir dir;
  const auto sim = testing::RunUmbra({"simulate", "--scene", "builtin:T", "--confocal", "--grid", "8x8",
                                      "--wall-size", "1", "--bins", "256", "--out", dir.file("c.h5"),
                                      "--scene-out", dir.file("missing-folder/truth.ply")});
  EXPECT_EQ(sim.exit_code, 1);
  EXPECT_NE(sim.err.find("missing-folder"), std::string::npos) << sim.err;
  EXPECT_TRUE(testing::ListDir(dir.path()).empty());
}

}  // namespace
}  // namespace umbra
