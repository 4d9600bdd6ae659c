// Wall time of `umbra diagnose`'s library call on a 16 x 16 x 448 confocal capture with a mesh (issue 12:
// target under 5 minutes): a tilted plate, sampled photon by photon with a concealed temporal blur of 30 ps
// (tests/recon/concealed_capture.h). Prints the time of each stage (wall and CPU seconds), the verdict and
// the ratio to the target.
//   diagnose_bench [--effect blur|none] [--write DIR]
// --write DIR also writes the capture (DIR/capture.h5) and the diagnosis' mesh (DIR/plate.ply), for the
// example in docs/diagnosis.md.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstring>

#include <string>

#include "bench/cpu_seconds.h"
#include "core/capture_io.h"
#include "core/mesh_io.h"
#include "recon/diagnose/diagnose.h"
#include "tests/recon/concealed_capture.h"

int main(int argc, char** argv) {
  using namespace umbra;
  bool blur = true;
  std::string write_dir;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--effect") == 0) blur = std::strcmp(argv[i + 1], "none") != 0;
    if (std::strcmp(argv[i], "--write") == 0) write_dir = argv[i + 1];
  }
  testing::ConcealedCase c;
  c.grid = 16;
  c.bins = 448;
  c.extra_sigma_ps = blur ? 30.0 : 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  auto cc = testing::MakeConcealedCapture(c);
  if (!cc.ok()) {
    std::fprintf(stderr, "diagnose_bench: %s\n", cc.status().message().c_str());
    return 1;
  }
  if (!write_dir.empty()) {
    const Status w = WriteCapture(cc->capture, write_dir + "/capture.h5");
    const Status m = w.ok() ? WritePly(cc->scene, write_dir + "/plate.ply") : w;
    if (!m.ok()) {
      std::fprintf(stderr, "diagnose_bench: %s\n", m.message().c_str());
      return 1;
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  const double cpu1 = bench::CpuSeconds();
  auto s = recon::diagnose::Diagnose(cc->capture, cc->scene, recon::diagnose::DiagnoseOptions{});
  const auto t2 = std::chrono::steady_clock::now();
  const double cpu2 = bench::CpuSeconds();
  if (!s.ok()) {
    std::fprintf(stderr, "diagnose_bench: %s\n", s.status().message().c_str());
    return 1;
  }
  const double simulate = std::chrono::duration<double>(t1 - t0).count();
  const double diagnose = std::chrono::duration<double>(t2 - t1).count();
  std::printf("capture 16x16x448 (%s), %d threads\n", blur ? "concealed temporal_blur 30 ps" : "clean",
              omp_get_max_threads());
  std::printf("simulate capture: %.1f s (%.1f s CPU)\n", simulate, cpu1);
  std::printf("diagnose: %.1f s (target 300 s: %.2fx of it), %.1f s CPU\n", diagnose, diagnose / 300.0,
              cpu2 - cpu1);
  std::printf("verdict:");
  for (const std::string& n : s->verdict) std::printf(" %s", n.c_str());
  std::printf("%s\n", s->verdict.empty() ? " (none)" : "");
  for (const auto& f : s->effects) {
    const std::string label = f.variant.empty() ? f.name : f.name + " (" + f.variant + ")";
    std::printf("  %-32s delta_bic %10.1f  %s\n", label.c_str(), f.delta_bic, f.accepted ? "accepted" : "");
  }
  return 0;
}
