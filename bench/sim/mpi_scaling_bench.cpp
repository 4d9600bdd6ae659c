// Speed-up of the renderer and of one synthesis iteration over MPI ranks (docs/scaling.md). In one run:
// rank 0 alone (a LocalCommunicator, the other ranks wait) and then all ranks together (the MPI world),
// the same render + gradient `--repeat` times each; prints wall and CPU time (CPU summed over ranks), the
// ratio, the time spent exchanging shares and the bytes exchanged per iteration, and the breakdown of a
// synthesis objective evaluation (render, gradient, meshing and loss; the last two run on every rank).
// Usage: mpirun -np P mpi_scaling_bench [--grid N] [--bins B] [--scene NAME] [--repeat K] [--threads T]
//        (without mpirun: one rank)
#include <time.h>

#include <algorithm>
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
  double wall = 0, cpu = 0, cpu_max = 0, communication = 0;  // cpu: all ranks; cpu_max: the busiest rank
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
  std::vector<double> cpus(world.size());
  world.AllGatherBytes(&cpu, std::vector<size_t>(world.size(), sizeof(double)), cpus.data());
  for (double c : cpus) t.cpu += c / repeat, t.cpu_max = std::max(t.cpu_max, c / repeat);
  t.communication = OrderedSum(world, t.communication) / world.size();
  return t;
}

struct Synthesis {
  bool ok = false;
  double wall = 0, render_s = 0, gradient_s = 0, meshing_s = 0, loss_s = 0;
  long elements = 0;
};

// One synthesis objective evaluation with gradient on `comm` (the other ranks wait when it is a rank's own).
Synthesis EvaluateSynthesis(Communicator& world, Communicator& comm, const Capture& measured, int threads) {
  Synthesis out;
  world.Barrier();
  const auto t0 = std::chrono::steady_clock::now();
  if (comm.size() > 1 || world.is_root()) {
    ScopedDefaultCommunicator scope(&comm);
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
    out.ok = objective.ok() && (*objective)->Evaluate(field, &value, &gradient).ok();
    if (out.ok) {
      const auto& k = (*objective)->counters();
      out.render_s = k.render_s, out.gradient_s = k.gradient_s, out.meshing_s = k.meshing_s,
      out.loss_s = k.loss_s;
      out.elements = static_cast<long>(k.contributions / (2.0 * measured.num_measurements()));
    }
  }
  world.Barrier();
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  ParallelSession parallel(&argc, &argv);
  Communicator& world = parallel.world();
  int grid = 32, bins = 512, repeat = 3, threads = 1;
  // The network of the cost model: latency per message step and bandwidth (100 Gb/s InfiniBand EDR).
  double latency_s = 2e-6, bandwidth_bytes_s = 10e9;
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
    else if (flag == "--latency-us")
      latency_s = 1e-6 * std::atof(argv[i + 1]);
    else if (flag == "--bandwidth-gbs")
      bandwidth_bytes_s = 1e9 * std::atof(argv[i + 1]);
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
  // The exchange alone (after a barrier, so no waiting for a slower rank): the two gathers of an iteration.
  double exchange_s = 0;
  {
    const std::vector<IndexRange> h = Partitions(long(grid) * grid, world.size()),
                                  g = Partitions(all.elements, world.size(), 64);
    std::vector<float> hist(size_t(grid) * grid * bins);
    std::vector<double> grad(size_t(all.elements) * 10);
    for (int i = 0; i < repeat; ++i) {
      world.Barrier();
      const auto tx = std::chrono::steady_clock::now();
      AllGatherRanges<float>(
          world,
          std::span<const float>(hist.data() + h[world.rank()].begin * bins, h[world.rank()].size() * bins),
          h, bins, hist);
      AllGatherRanges<double>(
          world,
          std::span<const double>(grad.data() + g[world.rank()].begin * 10, g[world.rank()].size() * 10), g,
          10, grad);
      exchange_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - tx).count() / repeat;
    }
  }

  // One synthesis objective evaluation (value and gradient; one iteration of the optimiser), alone and on
  // all ranks: where its time goes.
  Capture measured = target;
  {
    sim::RenderOptions o;
    o.convolve_irf = true;
    o.scale = 1e4;
    o.threads = threads;
    o.communicator = &alone;
    if (!sim::RenderTransients(*mesh, o, &measured).ok()) return 1;
    for (float& h : measured.histograms) h += 0.1f;
  }
  const Synthesis s1 = EvaluateSynthesis(world, alone, measured, threads);
  const Synthesis sp = EvaluateSynthesis(world, world, measured, threads);

  if (world.is_root()) {
    std::printf("mpi_scaling_bench: %s, confocal %dx%d, %d bins, %ld elements, %d thread(s) per rank\n",
                scene.c_str(), grid, grid, bins, all.elements, threads);
    std::printf("render + gradient, 1 rank : wall %.3f s  cpu %.3f s\n", one.wall, one.cpu_max);
    std::printf(
        "render + gradient, %d ranks: wall %.3f s  cpu %.3f s (all ranks), %.3f s (busiest rank)  exchange "
        "%.4f s\n",
        world.size(), all.wall, all.cpu, all.cpu_max, all.communication);
    std::printf(
        "speed-up %.2f x wall, %.2f x cpu of the busiest rank, on %d ranks; %.2f MB exchanged per "
        "iteration\n",
        one.wall / all.wall, one.cpu_max / all.cpu_max, world.size(), bytes / 1e6);
    std::printf("exchange alone (2 all-gathers after a barrier): %.4f s per iteration on %d ranks\n",
                exchange_s, world.size());
    if (!s1.ok || !sp.ok) {
      std::printf("synthesis evaluation failed\n");
      return 1;
    }
    for (const Synthesis* e : {&s1, &sp})
      std::printf(
          "synthesis iteration, %d rank(s): wall %.3f s = render %.3f + gradient %.3f + meshing %.3f + loss "
          "%.3f (%ld elements)\n",
          e == &s1 ? 1 : world.size(), e->wall, e->render_s, e->gradient_s, e->meshing_s, e->loss_s,
          e->elements);
    std::printf("synthesis iteration speed-up %.2f x on %d ranks\n", s1.wall / sp.wall, world.size());
    // Cost model of one synthesis iteration on P ranks, from the 1-rank figures: render + gradient split P
    // ways, meshing and loss on every rank (not split), and two ring all-gathers of the shares ((P-1)
    // latency steps, (P-1)/P of the bytes through each rank's link).
    const double compute = s1.render_s + s1.gradient_s, serial = s1.meshing_s + s1.loss_s;
    const double exchanged = 4.0 * grid * grid * bins + 80.0 * s1.elements;
    std::printf("model (latency %.1f us, %.1f GB/s, %.2f MB per iteration):\n", 1e6 * latency_s,
                1e-9 * bandwidth_bytes_s, exchanged / 1e6);
    std::printf("model  P  render+gradient   exchange  meshing+loss     total  speed-up\n");
    for (int p : {1, 2, 8, 16, 32, 64}) {
      const double comm =
          p > 1 ? 2 * (p - 1) * latency_s + (p - 1.0) / p * exchanged / bandwidth_bytes_s : 0.0;
      const double total = compute / p + comm + serial;
      std::printf("model %3d %12.4f s %10.4f s %10.4f s %8.4f s %6.1f x\n", p, compute / p, comm, serial,
                  total, (compute + serial) / total);
    }
  }
  return 0;
}
