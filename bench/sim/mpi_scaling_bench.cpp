// Speed-up of the renderer and of one synthesis iteration over MPI ranks (docs/scaling.md). In one run:
// rank 0 alone (a LocalCommunicator, the other ranks wait) and then all ranks together (the MPI world),
// the same render + gradient `--repeat` times each; prints wall and CPU time (CPU summed over ranks), the
// ratio, the time spent exchanging shares and the bytes exchanged per iteration, and the breakdown of a
// synthesis objective evaluation (render, gradient, meshing and loss; the last two run on every rank).
// Usage: mpirun -np P mpi_scaling_bench [--grid N] [--bins B] [--scene NAME] [--repeat K] [--threads T]
//        (without mpirun: one rank)
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/parallel_session.h"
#include "core/units.h"
#include "recon/synthesis/synthesis_objective.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"

namespace {

using namespace umbra;

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Timing {
  double wall = 0, cpu = 0, communication = 0;
  long elements = 0;
};

// `repeat` renders and gradients of `mesh` on `comm`; wall from a common start to the last rank's end.
Timing RenderAndGradient(Communicator& world, Communicator& comm, const Mesh& mesh, const Capture& target,
                         int threads, int repeat) {
  sim::RenderOptions o;
  o.convolve_irf = true;
  o.threads = threads;
  o.communicator = &comm;
  sim::TransientRenderer renderer(o);
  Capture c = target;
  std::vector<float> dL_dH(c.histograms.size(), 1.0f);
  std::vector<Eigen::Vector3d> grad;
  Timing t;
  world.Barrier();
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  if (comm.size() > 1 || world.is_root()) {
    for (int i = 0; i < repeat; ++i) {
      sim::RenderSummary rs, gs;
      if (!renderer.Render(mesh, &c, &rs).ok() ||
          !renderer.RenderWithGradient(mesh, c, dL_dH, &grad, nullptr, &gs).ok()) {
        std::fprintf(stderr, "mpi_scaling_bench: render failed\n");
        std::exit(1);
      }
      t.communication += (rs.communication_s + gs.communication_s) / repeat;
      t.elements = rs.elements;
    }
  }
  const double cpu = CpuSeconds() - cpu0;
  world.Barrier();
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeat;
  t.cpu = OrderedSum(world, cpu) / repeat;
  t.communication = OrderedSum(world, t.communication) / world.size();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  ParallelSession parallel(&argc, &argv);
  Communicator& world = parallel.world();
  int grid = 32, bins = 512, repeat = 3, threads = 1;
  std::string scene = "builtin:mannequin";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--grid")
      grid = std::atoi(argv[i + 1]);
    else if (flag == "--bins")
      bins = std::atoi(argv[i + 1]);
    else if (flag == "--repeat")
      repeat = std::atoi(argv[i + 1]);
    else if (flag == "--threads")
      threads = std::atoi(argv[i + 1]);
    else if (flag == "--scene")
      scene = argv[i + 1];
  }
  sim::SceneOptions so;
  so.depth_m = 0.6;
  so.size_m = 0.5;
  Result<Mesh> mesh = sim::MakeScene(scene, so);
  if (!mesh.ok()) {
    std::fprintf(stderr, "mpi_scaling_bench: %s\n", mesh.status().message().c_str());
    return 1;
  }
  Capture target = Capture::Zeros(ScanGeometry::ConfocalGrid({grid, grid}, 1.0),
                                  TimeAxis{bins, PicosecondsToSeconds(16.0), MetresToSeconds(0.8), false});
  SensorModel sm = SensorModel::Ideal();
  target.sensor_model = sm;

  LocalCommunicator alone;
  const Timing one = RenderAndGradient(world, alone, *mesh, target, threads, repeat);
  const Timing all = RenderAndGradient(world, world, *mesh, target, threads, repeat);
  const double bytes = 4.0 * grid * grid * bins + 80.0 * all.elements;

  // One synthesis objective evaluation (value and gradient) on the world: where its time goes.
  Capture measured = target;
  {
    sim::RenderOptions o;
    o.convolve_irf = true;
    o.scale = 1e4;
    o.threads = threads;
    if (!sim::RenderTransients(*mesh, o, &measured).ok()) return 1;
    for (float& h : measured.histograms) h += 0.1f;
  }
  recon::synthesis::SynthesisObjectiveOptions oo;
  oo.threads = threads;
  oo.mesh_spacing = 0.015;
  auto objective = recon::synthesis::SynthesisObjective::Make(measured, oo);
  std::vector<recon::synthesis::Blob> blobs;
  for (int i = 0; i < 16; ++i)
    blobs.push_back({Eigen::Vector3d(-0.15 + 0.1 * (i % 4), -0.15 + 0.1 * (i / 4), 0.6), 0.06, 2.0});
  const recon::synthesis::BlobField field(blobs, 0.08);
  double value = 0;
  std::vector<double> gradient;
  world.Barrier();
  const auto ts = std::chrono::steady_clock::now();
  const bool evaluated = objective.ok() && (*objective)->Evaluate(field, &value, &gradient).ok();
  world.Barrier();
  const double synthesis_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();

  if (world.is_root()) {
    std::printf("mpi_scaling_bench: %s, confocal %dx%d, %d bins, %ld elements, %d thread(s) per rank\n",
                scene.c_str(), grid, grid, bins, all.elements, threads);
    std::printf("render + gradient, 1 rank : wall %.3f s  cpu %.3f s\n", one.wall, one.cpu);
    std::printf("render + gradient, %d ranks: wall %.3f s  cpu %.3f s (all ranks)  exchange %.4f s\n",
                world.size(), all.wall, all.cpu, all.communication);
    std::printf("speed-up %.2f x on %d ranks (efficiency %.0f %%); %.2f MB exchanged per iteration\n",
                one.wall / all.wall, world.size(), 100.0 * one.wall / all.wall / world.size(), bytes / 1e6);
    if (evaluated) {
      const auto& k = (*objective)->counters();
      std::printf(
          "synthesis evaluation (value + gradient), %d ranks: wall %.3f s = render %.3f + gradient %.3f + "
          "meshing %.3f + loss %.3f (meshing and loss run on every rank)\n",
          world.size(), synthesis_wall, k.render_s, k.gradient_s, k.meshing_s, k.loss_s);
    } else {
      std::printf("synthesis evaluation failed: %s\n",
                  objective.ok() ? "empty level set" : objective.status().message().c_str());
    }
  }
  return 0;
}
