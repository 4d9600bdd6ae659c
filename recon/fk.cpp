#include "recon/internal/fk.h"

#include <cmath>

#include "recon/internal/fft.h"
#include "recon/internal/lct.h"
#include "recon/internal/method_run.h"
#include "recon/preprocess.h"

namespace umbra::recon {

struct FkMethod::Cache {
  int nx = 0, ny = 0, m = 0, threads = 0;
  std::unique_ptr<FftPlan> forward, backward;
  FftwBuffer<float> real;
  FftwBuffer<cfloat> half, full;
};

FkMethod::FkMethod() = default;
FkMethod::~FkMethod() = default;

Result<Volume> FkMethod::Reconstruct(const Capture& capture, const ReconOptions& options,
                                     ReconSummary* summary) {
  UMBRA_ASSIGN_OR_RETURN(MethodRun run, MethodRun::Start(capture, options));
  UMBRA_ASSIGN_OR_RETURN(ConfocalCube cube, ToConfocalCube(run.prep, /*bins_pow2=*/false));
  const int threads = run.threads;
  StageTimer& timer = run.timer;
  const double t_prep = timer.Lap();
  ProgressCounter stages(options.progress, "fk", 4);  // setup, fft, stolt, inverse fft

  const int nx = cube.nx, ny = cube.ny, m = cube.bins;
  const int px = 2 * nx, py = 2 * ny, pm = 2 * m;
  const std::vector<int> dims = {px, py, pm};
  const int hz = m + 1;
  Cache* c = cache_.get();
  const bool reused = c && c->nx == nx && c->ny == ny && c->m == m && c->threads == threads;
  if (!reused) {
    cache_ = std::make_unique<Cache>();
    c = cache_.get();
    c->nx = nx, c->ny = ny, c->m = m, c->threads = threads;
    c->forward = FftPlan::Make(FftPlan::Kind::kR2C, dims, threads);
    c->backward = FftPlan::Make(FftPlan::Kind::kC2CBackward, dims, threads, 1, /*in_place=*/true);
    if (!c->forward || !c->backward) return InternalError("fk: FFTW could not plan the transforms");
    c->real = FftwBuffer<float>(FftPlan::RealSize(dims));
    c->half = FftwBuffer<cfloat>(FftPlan::ComplexSize(dims));
    c->full = FftwBuffer<cfloat>(FftPlan::RealSize(dims));
  }
  const double t_setup = timer.Lap();
  stages.Add();

  // Amplitude with the t^2 radiometric correction, zero-padded.
  c->real.Zero();
#pragma omp parallel for collapse(2) schedule(static) num_threads(threads)
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy) {
      const float* in = cube.column(ix, iy);
      float* out = c->real.data() + (static_cast<size_t>(ix) * py + iy) * pm;
      for (int b = 0; b < m; ++b) {
        const float t = (b + 0.5f) / m;
        out[b] = std::sqrt(std::max(0.0f, in[b] * t * t));
      }
    }
  c->forward->Execute(c->real.data(), c->half.data());
  const double t_fft = timer.Lap();
  stages.Add();

  // Stolt interpolation. Normalised frequencies: kx/nx, ky/ny, kz/m; f_n = sqrt(cx^2 kx_n^2 + cy^2 ky_n^2
  // + kz_n^2) with cx = dp / (2 dx) (depth frequency per kz index is 1 / (m dp), per kx index 1 / (2 nx dx)).
  const double cx = cube.bin_width_m / (2 * cube.dx), cy = cube.bin_width_m / (2 * cube.dy);
  c->full.Zero();
#pragma omp parallel for collapse(2) schedule(static) num_threads(threads)
  for (int ix = 0; ix < px; ++ix)
    for (int iy = 0; iy < py; ++iy) {
      const double kx = static_cast<double>(ix < nx ? ix : ix - px) / nx;
      const double ky = static_cast<double>(iy < ny ? iy : iy - py) / ny;
      const double lateral = cx * cx * kx * kx + cy * cy * ky * ky;
      const cfloat* src = c->half.data() + (static_cast<size_t>(ix) * py + iy) * hz;
      cfloat* dst = c->full.data() + (static_cast<size_t>(ix) * py + iy) * pm;
      for (int j = 1; j < m; ++j) {
        const double kz = static_cast<double>(j) / m;
        const double f = std::sqrt(lateral + kz * kz);
        const double pos = f * m;  // index into the data spectrum along kz
        const int i0 = static_cast<int>(pos);
        if (i0 + 1 >= hz) break;  // f grows with kz: the rest lies beyond the sampled band
        const float w = static_cast<float>(pos - i0);
        const float jac = static_cast<float>(kz / f);
        dst[j] = jac * ((1.0f - w) * src[i0] + w * src[i0 + 1]);
      }
    }
  const double t_stolt = timer.Lap();
  stages.Add();
  c->backward->Execute(c->full.data(), c->full.data());
  const double t_ifft = timer.Lap();
  stages.Add();

  int ix0, iy0, iz0;
  Volume vol = CubeVolume(cube, run.bounds(options), &ix0, &iy0, &iz0);
  const float scale = 1.0f / static_cast<float>(FftPlan::RealSize(dims));
#pragma omp parallel for collapse(2) schedule(static) num_threads(threads)
  for (int ix = 0; ix < vol.nx; ++ix)
    for (int iy = 0; iy < vol.ny; ++iy) {
      const cfloat* in = c->full.data() + (static_cast<size_t>(ix + ix0) * py + iy + iy0) * pm;
      for (int iz = 0; iz < vol.nz; ++iz) vol.at(ix, iy, iz) = std::norm(in[iz + iz0] * scale);
    }

  if (summary) {
    summary->AddTiming("preprocess", t_prep);
    summary->AddTiming("setup", t_setup);
    summary->AddTiming("fft", t_fft);
    summary->AddTiming("stolt", t_stolt);
    summary->AddTiming("ifft", t_ifft);
    run.Close(name(), summary);
    summary->used["cube"] = cube.used;
    summary->parameters = {
        {"padded_size", dims}, {"interpolation", "linear in kz"}, {"plans_reused", reused}};
  }
  return vol;
}

}  // namespace umbra::recon
