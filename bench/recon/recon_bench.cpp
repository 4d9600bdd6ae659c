// Wall time of the reconstruction methods on a 64 x 64 x 512 confocal capture: the real LCT exit sign
// (O'Toole 2018) summed 4x in time (4 ps -> 16 ps, 2048 -> 512 bins), or, when the shared data is absent,
// a simulated capture of the same size. Prints each method's median of 3 runs after a warm-up (FFT plans
// and kernels cached), the thread count, and the ratio to the target of issue 4.
//   recon_bench [path/to/data_exit_sign.mat] [--threads N]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/cpu_seconds.h"
#include "core/capture_io.h"
#include "core/thread_count.h"
#include "recon/method.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"

namespace {

using namespace umbra;

using bench::CpuSeconds;

Capture Downsample4(const Capture& c) {
  Capture d = c;
  const int bins = c.time.bins / 4;
  d.time.bins = bins;
  d.time.bin_width_s *= 4;
  d.histograms.assign(static_cast<size_t>(c.num_measurements()) * bins, 0.0f);
  d.raw_counts.clear();
  for (int m = 0; m < c.num_measurements(); ++m)
    for (int t = 0; t < bins * 4; ++t)
      d.histograms[static_cast<size_t>(m) * bins + t / 4] += c.histogram(m)[t];
  return d;
}

Result<Capture> Simulated() {
  sim::SceneOptions so;
  so.depth_m = 0.8;
  so.size_m = 0.5;
  UMBRA_ASSIGN_OR_RETURN(Mesh mesh, sim::MakeScene("builtin:T", so));
  Capture c;
  c.geometry = ScanGeometry::ConfocalGrid({64, 64}, 0.8);
  c.time = TimeAxis{512, PicosecondsToSeconds(16), 0.0, false};
  UMBRA_RETURN_IF_ERROR(sim::RenderTransients(mesh, sim::RenderOptions{}, &c));
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else {
      path = a;
    }
  }
  if (path.empty()) {
    const char* env = std::getenv("UMBRA_SHARED_DATA");
    path = std::string(env ? env : UMBRA_DEFAULT_SHARED_DATA) + "/lct/data_exit_sign.mat";
  }
  Capture capture;
  std::string source;
  if (std::filesystem::exists(path)) {
    auto c = ReadCapture(path);
    if (!c.ok()) {
      std::fprintf(stderr, "recon_bench: %s\n", c.status().ToString().c_str());
      return 1;
    }
    capture = Downsample4(*c);
    source = path + " (4x temporal downsampling)";
  } else {
    auto c = Simulated();
    if (!c.ok()) {
      std::fprintf(stderr, "recon_bench: %s\n", c.status().ToString().c_str());
      return 1;
    }
    capture = std::move(*c);
    source = "simulated builtin:T at 0.8 m (shared data absent)";
  }
  const int used_threads = ResolveThreadCount(threads);
  std::printf("capture: %s\n", source.c_str());
  std::printf("size: %d x %d x %d, threads: %d, hardware threads: %d\n", capture.geometry.laser_grid.nx,
              capture.geometry.laser_grid.ny, capture.time.bins, used_threads, omp_get_num_procs());
  struct Case {
    const char* method;
    double target_s;
    int voxels;
  };
  const std::vector<Case> cases = {{"lct", 0.5, 0}, {"fk", 1.0, 0}, {"phasor", 2.0, 0}, {"fbp", 2.0, 64}};
  double load = 0;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0;
    std::fclose(f);
  }
  std::printf("load average (1 min) before: %.2f\n", load);
  std::printf("%-8s %-14s %10s %10s %10s %8s\n", "method", "volume", "median_s", "cpu_s", "target_s",
              "ratio");
  for (const Case& k : cases) {
    auto method = recon::MakeMethod(k.method);
    if (!method.ok()) return 1;
    recon::ReconOptions o;
    o.threads = threads;
    o.gate_m = 0.72;  // the paper's first 600 native bins
    o.voxels = k.voxels;
    std::vector<double> times, cpu;
    recon::ReconSummary summary;
    std::string shape;
    for (int run = 0; run < 4; ++run) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = CpuSeconds();
      summary = recon::ReconSummary{};
      auto vol = (*method)->Reconstruct(capture, o, &summary);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!vol.ok()) {
        std::fprintf(stderr, "recon_bench: %s: %s\n", k.method, vol.status().ToString().c_str());
        return 1;
      }
      shape = std::to_string(vol->nx) + "x" + std::to_string(vol->ny) + "x" + std::to_string(vol->nz);
      if (run > 0) times.push_back(s), cpu.push_back(CpuSeconds() - c0);  // run 0 plans FFTs, builds kernels
    }
    std::sort(times.begin(), times.end());
    std::sort(cpu.begin(), cpu.end());
    const double med = times[times.size() / 2];
    std::printf("%-8s %-14s %10.3f %10.3f %10.2f %8.2f\n", k.method, shape.c_str(), med, cpu[cpu.size() / 2],
                k.target_s, med / k.target_s);
    std::string stages;
    for (const auto& [stage, sec] : summary.timings_s)
      stages += " " + stage + "=" + std::to_string(sec).substr(0, 5);
    std::printf("         stages of the last run:%s\n", stages.c_str());
  }
  return 0;
}
