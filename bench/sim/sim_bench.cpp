// Throughput of the fast transient renderer, its gradient, the sensor model and the photon sampler.
// Prints (triangle x measurement) contributions per second, single- and multi-threaded, for confocal
// 16x16 and 64x64 grids and 1k-100k triangle meshes. Usage: sim_bench [--quick | --gradient]
#include <omp.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/units.h"
#include "sim/path_tracer.h"
#include "sim/photon_sampler.h"
#include "sim/scenes.h"
#include "sim/sensor_response.h"
#include "sim/transient_renderer.h"

namespace {

using umbra::Capture;
using umbra::Mesh;

// A bumpy n x n height field, 0.5 m across at 0.5 m depth, facing the wall: 2 n^2 triangles.
Mesh Terrain(int n) {
  Mesh m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double x = -0.25 + 0.5 * i / n, y = -0.25 + 0.5 * j / n;
      m.vertices.push_back({x, y, 0.5 + 0.03 * std::sin(17 * x) * std::cos(11 * y)});
    }
  auto id = [n](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      m.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
      m.faces.push_back({id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)});
    }
  return m;
}

// CPU time of the whole process (all threads): less sensitive than wall time to other load on the machine.
double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double Seconds(const std::chrono::steady_clock::time_point& t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const bool gradient_only = argc > 1 && std::strcmp(argv[1], "--gradient") == 0;
  const int max_threads = omp_get_max_threads();
  std::printf(
      "fast renderer: confocal grid, 256 bins of 14 ps, Lambertian, no visibility; %d threads available\n",
      max_threads);
  std::printf("%8s %8s %9s %8s %10s %12s %12s %14s %8s\n", "grid", "tris", "elements", "threads", "ms/render",
              "tri*meas/s", "elem*meas/s", "per-cpu-s", "speedup");
  const int sizes[] = {23, 71, 224};  // 1058, 10082, 100352 triangles
  for (int grid : {16, 64}) {
    if (gradient_only) break;
    for (int n : sizes) {
      const Mesh mesh = Terrain(n);
      Capture c = Capture::Zeros(umbra::ScanGeometry::ConfocalGrid({grid, grid}, 1.0),
                                 umbra::TimeAxis::FromPath(256, umbra::SecondsToMetres(14e-12), 0.9, false));
      double single = 0.0;
      for (int threads : {1, max_threads}) {
        umbra::sim::RenderOptions o;
        o.threads = threads;
        umbra::sim::TransientRenderer r(o);
        umbra::sim::RenderSummary s;
        const double work = double(mesh.num_faces()) * grid * grid;
        const int reps = quick ? 1 : std::clamp(static_cast<int>(2e9 / work), 1, 20);
        double best = 1e300, best_cpu = 1e300;
        for (int k = 0; k < reps + 1; ++k) {  // the first run warms up
          const auto t0 = std::chrono::steady_clock::now();
          const double c0 = CpuSeconds();
          if (!r.Render(mesh, &c, &s).ok()) return 1;
          if (k > 0 || reps == 0) {
            best = std::min(best, Seconds(t0));
            best_cpu = std::min(best_cpu, CpuSeconds() - c0);
          }
        }
        if (threads == 1) single = best;
        std::printf("%5dx%-3d %8d %9ld %8d %10.2f %12.3g %12.3g %14.3g %8.2f\n", grid, grid, mesh.num_faces(),
                    s.elements, threads, best * 1e3, work / best, double(s.elements) * grid * grid / best,
                    work / best_cpu, single / best);
        if (max_threads == 1) break;
      }
    }
  }

  {  // Gradient (vector-Jacobian product) cost relative to a render: best CPU time of 3, one thread.
    const Mesh mesh = Terrain(71);
    Capture c = Capture::Zeros(umbra::ScanGeometry::ConfocalGrid({16, 16}, 1.0),
                               umbra::TimeAxis::FromPath(256, umbra::SecondsToMetres(14e-12), 0.9, false));
    std::vector<float> g(c.histograms.size(), 1.0f);
    std::vector<Eigen::Vector3d> dv;
    std::vector<double> da;
    umbra::sim::RenderOptions o;
    o.threads = 1;
    auto best_of = [&](auto&& f) {
      double best = 1e300;
      for (int k = 0; k < 3; ++k) {
        const double c0 = CpuSeconds();
        if (!f()) return -1.0;
        best = std::min(best, CpuSeconds() - c0);
      }
      return best;
    };
    umbra::sim::TransientRenderer r(o);
    const double tr = best_of([&] { return r.Render(mesh, &c).ok(); });
    const double tg = best_of([&] { return r.RenderWithGradient(mesh, c, g, &dv, &da).ok(); });
    o.fast_adjoint = false;
    umbra::sim::TransientRenderer ref(o);
    const double tref = best_of([&] { return ref.RenderWithGradient(mesh, c, g, &dv, &da).ok(); });
    if (tr < 0 || tg < 0 || tref < 0) return 1;
    std::printf(
        "gradient: %d triangles into 16x16x256, 1 thread, CPU time: render %.1f ms, gradient %.1f ms (%.1f "
        "renders; dual-number reference kernel %.1f ms = %.1f renders)\n",
        mesh.num_faces(), tr * 1e3, tg * 1e3, tg / tr, tref * 1e3, tref / tr);
  }

  if (gradient_only) return 0;
  {  // Accuracy: fast renderer against the path tracer at three bounces (the test scenes, more samples).
    for (const char* name : {"builtin:plate", "builtin:sphere"}) {
      umbra::sim::SceneOptions so;
      so.tilt_deg = std::string(name) == "builtin:plate" ? 30 : 0;
      so.size_m = std::string(name) == "builtin:plate" ? 0.4 : 0.3;
      so.depth_m = 0.55;
      auto mesh = umbra::sim::MakeScene(name, so);
      if (!mesh.ok()) return 1;
      Capture fast = Capture::Zeros(umbra::ScanGeometry::ConfocalGrid({4, 4}, 0.8),
                                    umbra::TimeAxis::FromPath(128, 0.01, 0.7, false));
      Capture traced = fast;
      if (!umbra::sim::RenderTransients(*mesh, {}, &fast, nullptr).ok()) return 1;
      umbra::sim::PathTracerOptions po;
      po.samples_per_laser_point = quick ? 1 << 18 : 1 << 21;
      umbra::sim::PathTracerSummary ps;
      if (!umbra::sim::PathTraceTransients(*mesh, po, &traced, &ps).ok()) return 1;
      double num = 0, den = 0;
      for (size_t i = 0; i < fast.histograms.size(); ++i) {
        num += std::pow(double(traced.histograms[i]) - fast.histograms[i], 2);
        den += std::pow(double(fast.histograms[i]), 2);
      }
      std::printf(
          "fast vs path tracer (3 bounces, %s, 4x4 confocal, 128 x 1 cm bins, %lld paths/point): "
          "relative L2 %.4f (path tracer %.2f s)\n",
          name, static_cast<long long>(po.samples_per_laser_point), std::sqrt(num / den), ps.seconds);
    }
  }

  {  // Photon sampler throughput (simulated time tagger).
    umbra::TimeAxis t = umbra::TimeAxis::FromPath(1024, umbra::SecondsToMetres(4e-12), 0.0, false);
    std::vector<double> expected(1024, 0.0);
    for (int b = 0; b < 1024; ++b) expected[b] = std::exp(-0.5 * std::pow((b - 400) / 30.0, 2));
    double sum = 0;
    for (double v : expected) sum += v;
    for (double& v : expected) v *= 0.05 / sum;  // 5 % detection probability per pulse (TCSPC regime)
    umbra::SensorModel model;
    model.dead_time_ns = 20;
    model.afterpulsing_probability = 0.01;
    auto sampler = umbra::sim::PhotonSampler::Create(expected, t, model, 0, {});
    if (!sampler.ok()) return 1;
    std::vector<umbra::sim::PhotonEvent> events;
    events.reserve(1 << 20);
    const auto t0 = std::chrono::steady_clock::now();
    long photons = 0;
    const long pulses = quick ? 20000000 : 200000000;
    for (long done = 0; done < pulses; done += 1000000) {
      events.clear();
      sampler->Next(1000000, &events);
      photons += static_cast<long>(events.size());
    }
    const double s = Seconds(t0);
    std::printf("photon sampler: %ld photons from %ld pulses in %.2f s: %.3g photons/s (one thread)\n",
                photons, pulses, s, photons / s);
  }
  return 0;
}
