// Under `mpirun -np 2`: the renderer, its gradient and the synthesis objective on the MPI world give what
// one process gives, bit for bit, on every rank (the world's result against a LocalCommunicator's).
#include <gtest/gtest.h>

#include <cstring>

#include "core/parallel_session.h"
#include "core/units.h"
#include "recon/synthesis/synthesis_objective.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"

namespace umbra {
namespace {

template <typename T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

Mesh Scene(const char* name) {
  sim::SceneOptions so;
  so.depth_m = 0.5;
  so.size_m = 0.3;
  so.tilt_deg = 20;
  Result<Mesh> mesh = sim::MakeScene(name, so);
  EXPECT_TRUE(mesh.ok()) << mesh.status().ToString();
  return *mesh;
}

Capture Target() {
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({8, 8}, 0.5),
                             TimeAxis{128, PicosecondsToSeconds(32.0), MetresToSeconds(0.7), false});
  SensorModel sm = SensorModel::Ideal();
  sm.irf.sigma_ps = 30;
  c.sensor_model = sm;
  return c;
}

TEST(Mpi, RunsOnSeveralRanks) {
  ASSERT_TRUE(LaunchedByMpiLauncher()) << "run this binary with mpirun -np 2";
  EXPECT_GE(DefaultCommunicator().size(), 2);
}

TEST(Mpi, OrderedSumIsTheRankOrderSumOnEveryRank) {
  Communicator& world = DefaultCommunicator();
  const double mine = world.rank() == 0 ? 1e16 : 1.0;
  double expected = 0;
  for (int r = 0; r < world.size(); ++r) expected += r == 0 ? 1e16 : 1.0;
  EXPECT_EQ(OrderedSum(world, mine), expected);
}

TEST(Mpi, RenderAndGradientMatchOneProcess) {
  const Mesh mesh = Scene("builtin:S");
  sim::RenderOptions o;
  o.convolve_irf = true;
  LocalCommunicator local;
  Capture alone = Target(), together = Target();
  sim::RenderOptions ol = o;
  ol.communicator = &local;
  sim::TransientRenderer one(ol), world(o);
  sim::RenderSummary rs;
  ASSERT_TRUE(one.Render(mesh, &alone).ok());
  ASSERT_TRUE(world.Render(mesh, &together, &rs).ok());
  EXPECT_EQ(rs.ranks, DefaultCommunicator().size());
  EXPECT_TRUE(SameBits(alone.histograms, together.histograms)) << "rank " << DefaultCommunicator().rank();

  std::vector<float> dL_dH(alone.histograms.size());
  for (size_t i = 0; i < dL_dH.size(); ++i) dL_dH[i] = static_cast<float>(std::cos(0.11 * i));
  std::vector<Eigen::Vector3d> gv1, gv2;
  std::vector<double> ga1, ga2;
  ASSERT_TRUE(one.RenderWithGradient(mesh, alone, dL_dH, &gv1, &ga1).ok());
  ASSERT_TRUE(world.RenderWithGradient(mesh, together, dL_dH, &gv2, &ga2).ok());
  ASSERT_EQ(gv1.size(), gv2.size());
  EXPECT_EQ(std::memcmp(gv1.data(), gv2.data(), gv1.size() * sizeof(Eigen::Vector3d)), 0);
  EXPECT_TRUE(SameBits(ga1, ga2));
}

TEST(Mpi, SynthesisObjectiveAndGradientMatchOneProcess) {
  // The measurement: a plate rendered by one process, as counts with a background.
  Capture measured = Target();
  {
    LocalCommunicator local;
    sim::RenderOptions o;
    o.convolve_irf = true;
    o.scale = 1e5;
    o.communicator = &local;
    ASSERT_TRUE(sim::RenderTransients(Scene("builtin:plate"), o, &measured).ok());
    for (float& h : measured.histograms) h += 0.5f;
    measured.sensor_model->background_counts_per_bin = 0.5;
  }
  using recon::synthesis::Blob;
  const recon::synthesis::BlobField field({Blob{Eigen::Vector3d(-0.03, -0.02, 0.5), 0.035, 2.0},
                                           Blob{Eigen::Vector3d(0.04, 0.0, 0.52), 0.03, 2.5}},
                                          0.05);
  recon::synthesis::SynthesisObjectiveOptions oo;
  oo.mesh_spacing = 0.02;
  auto evaluate = [&](double* value, std::vector<double>* grad) {
    auto objective = recon::synthesis::SynthesisObjective::Make(measured, oo);
    ASSERT_TRUE(objective.ok()) << objective.status().ToString();
    ASSERT_TRUE((*objective)->Evaluate(field, value, grad).ok());
  };
  double v_world = 0, v_one = 0;
  std::vector<double> g_world, g_one;
  evaluate(&v_world, &g_world);
  {
    LocalCommunicator local;
    ScopedDefaultCommunicator scope(&local);
    evaluate(&v_one, &g_one);
  }
  EXPECT_GT(v_one, 0);
  EXPECT_EQ(std::memcmp(&v_world, &v_one, sizeof(double)), 0) << v_world << " vs " << v_one;
  EXPECT_TRUE(SameBits(g_world, g_one));
  // And every rank holds the same value.
  EXPECT_EQ(OrderedSum(DefaultCommunicator(), v_world), DefaultCommunicator().size() * v_world);
}

}  // namespace
}  // namespace umbra

int main(int argc, char** argv) {
  umbra::ParallelSession parallel(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
