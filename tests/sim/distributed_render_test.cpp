// The renderer split over ranks (transient_renderer.h: measurements for Render, elements for the gradient)
// gives one process's histograms and gradients bit for bit, on every rank; ranks are threads here
// (tests/support/thread_ranks.h), real MPI ranks in tests/mpi.
#include <gtest/gtest.h>

#include <cstring>
#include <mutex>

#include "sim/scenes.h"
#include "sim/transient_renderer.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/thread_ranks.h"

namespace umbra::sim {
namespace {

Mesh Bowl(bool face_albedo) {
  SceneOptions so;
  so.depth_m = 0.45;
  so.size_m = 0.3;
  so.tilt_deg = 15;
  so.sphere_subdivisions = 2;
  Result<Mesh> mesh = MakeScene("builtin:bowl", so);
  EXPECT_TRUE(mesh.ok()) << mesh.status().ToString();
  if (face_albedo)
    for (int f = 0; f < mesh->num_faces(); ++f) mesh->face_albedo.push_back(0.3 + 0.5 * (f % 7) / 7.0);
  return *mesh;
}

Capture NonConfocal() {
  return Capture::Zeros(ScanGeometry::LaserSensorGrids({2, 2}, 0.4, {5, 4}, 0.6),
                        TimeAxis::FromPath(160, 0.008, 0.5, false));
}

template <typename T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

struct Rendered {
  std::vector<float> histograms;
  std::vector<Eigen::Vector3d> d_vertices;
  std::vector<double> d_albedo;
  RenderSummary summary;
};

Rendered RenderOn(Communicator* comm, const Mesh& mesh, const Capture& target, RenderOptions options) {
  options.threads = 1;
  options.communicator = comm;
  Rendered out;
  TransientRenderer renderer(options);
  Capture c = target;
  EXPECT_TRUE(renderer.Render(mesh, &c, &out.summary).ok());
  out.histograms = c.histograms;
  // dL/dH: a smooth function of the measurement and the bin, so every element matters.
  std::vector<float> dL_dH(c.histograms.size());
  for (size_t i = 0; i < dL_dH.size(); ++i) dL_dH[i] = static_cast<float>(std::sin(0.37 * i) + 0.2);
  EXPECT_TRUE(renderer.RenderWithGradient(mesh, c, dL_dH, &out.d_vertices, &out.d_albedo).ok());
  return out;
}

void ExpectSameOnEveryRank(const Mesh& mesh, const Capture& target, const RenderOptions& options, int ranks) {
  const Rendered one = RenderOn(nullptr, mesh, target, options);
  ASSERT_GT(testing::Sum(one.histograms), 0.0);
  double largest = 0;
  for (const Eigen::Vector3d& g : one.d_vertices) largest = std::max(largest, g.norm());
  ASSERT_GT(largest, 0.0) << "a zero gradient would not test the gather";
  std::mutex mutex;
  std::vector<Rendered> per_rank(ranks);
  umbra::testing::RunOnThreadRanks(ranks, [&](Communicator& comm) {
    Rendered r = RenderOn(&comm, mesh, target, options);
    std::lock_guard<std::mutex> lock(mutex);
    per_rank[comm.rank()] = std::move(r);
  });
  for (int r = 0; r < ranks; ++r) {
    const Rendered& got = per_rank[r];
    EXPECT_TRUE(SameBits(got.histograms, one.histograms)) << ranks << " ranks, rank " << r;
    ASSERT_EQ(got.d_vertices.size(), one.d_vertices.size());
    bool same_vertices = true;
    for (size_t v = 0; v < got.d_vertices.size(); ++v)
      same_vertices &=
          std::memcmp(got.d_vertices[v].data(), one.d_vertices[v].data(), 3 * sizeof(double)) == 0;
    EXPECT_TRUE(same_vertices) << ranks << " ranks, rank " << r << ": vertex gradient differs";
    EXPECT_TRUE(SameBits(got.d_albedo, one.d_albedo)) << ranks << " ranks, rank " << r;
    EXPECT_EQ(got.summary.ranks, ranks);
    // The energy is a sum of per-rank partials (rank order): equal to rounding.
    EXPECT_NEAR(got.summary.total_energy, one.summary.total_energy, 1e-12 * one.summary.total_energy);
  }
}

TEST(DistributedRender, ConfocalFastKernelsMatchOneProcessBitForBit) {
  const Mesh mesh = Bowl(false);
  const Capture target = testing::ConfocalCapture(6, 0.6, 128, 0.01, 0.6);
  for (int ranks : {2, 3}) ExpectSameOnEveryRank(mesh, target, RenderOptions{}, ranks);
}

TEST(DistributedRender, NonConfocalGenericKernelsWithIrfAndFaceAlbedoMatchOneProcess) {
  const Mesh mesh = Bowl(true);
  RenderOptions o;
  o.float_kernel = false;
  o.fast_adjoint = false;
  o.convolve_irf = true;
  Irf irf;
  irf.sigma_ps = 40;
  o.irf = irf;
  ExpectSameOnEveryRank(mesh, NonConfocal(), o, 2);
}

TEST(DistributedRender, MoreRanksThanWorkLeavesSomeRanksIdle) {
  // A two-triangle square: few elements and 4 measurements; 5 ranks get empty shares.
  const Mesh mesh = testing::Square(Eigen::Vector3d(0.0, 0.0, 0.4), 0.1, 20);
  RenderOptions o;
  o.max_subdivision_level = 0;
  ExpectSameOnEveryRank(mesh, testing::ConfocalCapture(2, 0.4, 96, 0.01, 0.6), o, 5);
}

}  // namespace
}  // namespace umbra::sim
