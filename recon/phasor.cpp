#include "recon/internal/phasor.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "core/units.h"
#include "recon/internal/ellipsoid_sum.h"
#include "recon/internal/fft.h"
#include "recon/internal/lct.h"
#include "recon/internal/method_run.h"

namespace umbra::recon {

double PhasorPulse::Weight(double f) const {
  // Fourier transform of exp(-p^2 / (2 sigma^2)) exp(i 2 pi p / lambda), normalised to peak 1.
  const double d = f - 1.0 / wavelength_m;
  return std::exp(-2.0 * kPi * kPi * sigma_m * sigma_m * d * d);
}

namespace {

// Length of the zero-padded transform: room for the pulse's tails, even.
int PaddedLength(int bins, double bin_width_m, const PhasorPulse& pulse) {
  int tp = bins + static_cast<int>(std::ceil(6.0 * pulse.sigma_m / bin_width_m));
  return tp + (tp & 1);
}

// Frequency bins [lo, hi] of a length-tp transform where the pulse's weight exceeds 1e-3.
void Band(int tp, double bin_width_m, const PhasorPulse& pulse, int* lo, int* hi) {
  const double df = 1.0 / (tp * bin_width_m);
  *lo = tp / 2;
  *hi = 0;
  for (int k = 1; k <= tp / 2; ++k)
    if (pulse.Weight(k * df) > 1e-3) *lo = std::min(*lo, k), *hi = std::max(*hi, k);
}

// Phasor fields of `n` histograms of `bins` (stride `bins`) into out[m * bins + b].
Status FilterAll(const float* hist, int n, int bins, double dp, const PhasorPulse& pulse, int threads,
                 std::vector<cfloat>* out) {
  const int tp = PaddedLength(bins, dp, pulse);
  const int hc = tp / 2 + 1;
  auto r2c = FftPlan::Make(FftPlan::Kind::kR2C, {tp}, threads, n);
  auto c2c = FftPlan::Make(FftPlan::Kind::kC2CBackward, {tp}, threads, n, /*in_place=*/true);
  if (!r2c || !c2c) return InternalError("phasor: FFTW could not plan the transforms");
  FftwBuffer<float> real(static_cast<size_t>(n) * tp);
  FftwBuffer<cfloat> half(static_cast<size_t>(n) * hc), full(static_cast<size_t>(n) * tp);
  real.Zero();
  full.Zero();
  for (int m = 0; m < n; ++m)
    std::copy_n(hist + static_cast<size_t>(m) * bins, bins, &real[static_cast<size_t>(m) * tp]);
  r2c->Execute(real.data(), half.data());
  const double df = 1.0 / (tp * dp);
  std::vector<float> w(hc);
  for (int k = 0; k < hc; ++k) w[k] = k == 0 ? 0.0f : static_cast<float>(pulse.Weight(k * df) / tp);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int m = 0; m < n; ++m)
    for (int k = 1; k < hc; ++k)
      full[static_cast<size_t>(m) * tp + k] = half[static_cast<size_t>(m) * hc + k] * w[k];
  c2c->Execute(full.data(), full.data());
  out->resize(static_cast<size_t>(n) * bins);
  for (int m = 0; m < n; ++m)
    std::copy_n(&full[static_cast<size_t>(m) * tp], bins, out->data() + static_cast<size_t>(m) * bins);
  return Status::Ok();
}

// Fast RSD for a confocal cube (Liu et al. 2020).
Status ConfocalRsd(const ConfocalCube& cube, const PhasorPulse& pulse, const std::vector<double>& zs, int ix0,
                   int iy0, int threads, const ProgressCallback& progress, Volume* vol,
                   nlohmann::json* used) {
  const int nx = cube.nx, ny = cube.ny, bins = cube.bins;
  const double dp = cube.bin_width_m;
  const int tp = PaddedLength(bins, dp, pulse);
  const int hc = tp / 2 + 1;
  int klo, khi;
  Band(tp, dp, pulse, &klo, &khi);
  if (khi < klo)
    return InvalidArgumentError("phasor: the virtual wavelength lies beyond the time resolution");
  const int nf = khi - klo + 1;
  const double df = 1.0 / (tp * dp);
  const int px = 2 * nx, py = 2 * ny;
  const size_t plane = static_cast<size_t>(px) * py;

  // Spectra of the transients, then the band's lateral fields, 2-D FFT'd once.
  auto r2c = FftPlan::Make(FftPlan::Kind::kR2C, {tp}, threads, nx * ny);
  auto fwd2 = FftPlan::Make(FftPlan::Kind::kC2CForward, {px, py}, 1, 1, /*in_place=*/true);
  auto bwd2 = FftPlan::Make(FftPlan::Kind::kC2CBackward, {px, py}, 1, 1, /*in_place=*/true);
  if (!r2c || !fwd2 || !bwd2) return InternalError("phasor: FFTW could not plan the transforms");
  FftwBuffer<cfloat> spectra(static_cast<size_t>(nx) * ny * hc);
  {
    FftwBuffer<float> real(static_cast<size_t>(nx) * ny * tp);
    real.Zero();
    for (int c = 0; c < nx * ny; ++c)
      std::copy_n(cube.data.data() + static_cast<size_t>(c) * bins, bins, &real[static_cast<size_t>(c) * tp]);
    r2c->Execute(real.data(), spectra.data());
  }
  FftwBuffer<cfloat> fields(plane * nf);
  fields.Zero();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int j = 0; j < nf; ++j) {
    const int k = klo + j;
    const float w = static_cast<float>(pulse.Weight(k * df));
    cfloat* f = fields.data() + plane * j;
    for (int ix = 0; ix < nx; ++ix)
      for (int iy = 0; iy < ny; ++iy)
        f[ix * py + iy] = w * spectra[(static_cast<size_t>(ix) * ny + iy) * hc + k];
    fwd2->Execute(f, f);
  }

  // Per depth plane: sum over frequencies of field x RSD kernel, in the lateral spectral domain.
  const int nz = static_cast<int>(zs.size());
  const float norm = 1.0f / static_cast<float>(plane * tp);
  ProgressCounter planes_done(progress, "propagation", nz);
#pragma omp parallel num_threads(threads)
  {
    FftwBuffer<cfloat> kernel(plane), acc(plane), cur(plane), step(plane);
    std::vector<float> inv_r(plane);
#pragma omp for schedule(dynamic, 1)
    for (int iz = 0; iz < nz; ++iz) {
      const double z = zs[iz];
      for (int ix = 0; ix < px; ++ix)
        for (int iy = 0; iy < py; ++iy) {
          const double ox = (ix < nx ? ix : ix - px) * cube.dx, oy = (iy < ny ? iy : iy - py) * cube.dy;
          const double r = std::sqrt(ox * ox + oy * oy + z * z);
          // Path of the round trip 2r; bin b of the cube is centred on path (b + 0.5) dp.
          const double path = 2 * r - 0.5 * dp;
          const size_t p = static_cast<size_t>(ix) * py + iy;
          inv_r[p] = static_cast<float>(1.0 / r);
          cur[p] = std::polar(1.0, 2 * kPi * klo * df * path);
          step[p] = std::polar(1.0, 2 * kPi * df * path);
        }
      acc.Zero();
      for (int j = 0; j < nf; ++j) {
        for (size_t p = 0; p < plane; ++p) {
          kernel[p] = cur[p] * inv_r[p];
          cur[p] *= step[p];
        }
        fwd2->Execute(kernel.data(), kernel.data());
        const cfloat* f = fields.data() + plane * j;
        for (size_t p = 0; p < plane; ++p) acc[p] += f[p] * kernel[p];
      }
      bwd2->Execute(acc.data(), acc.data());
      for (int ix = 0; ix < vol->nx; ++ix)
        for (int iy = 0; iy < vol->ny; ++iy)
          vol->at(ix, iy, iz) = std::abs(acc[static_cast<size_t>(ix + ix0) * py + iy + iy0]) * norm;
      planes_done.Add();
    }
  }
  (*used)["propagator"] = "rsd_fft_confocal";
  (*used)["frequencies"] = nf;
  (*used)["padded_bins"] = tp;
  return Status::Ok();
}

// Time-domain RSD by direct summation over the (laser, sensor) pairs: any geometry.
Status PairRsd(const PreparedCapture& prep, const PhasorPulse& pulse, int threads,
               const ProgressCallback& progress, Volume* vol, nlohmann::json* used) {
  const int n = prep.num_measurements(), bins = prep.time.bins;
  std::vector<cfloat> field;
  UMBRA_RETURN_IF_ERROR(
      FilterAll(prep.histograms.data(), n, bins, prep.time.bin_width_m(), pulse, threads, &field));
  SumOverEllipsoids<cfloat>(
      prep, *vol, threads, [&](int m) { return field.data() + static_cast<size_t>(m) * bins; },
      [&](int ix, int iy, const std::vector<cfloat>& acc) {
        for (int iz = 0; iz < vol->nz; ++iz) vol->at(ix, iy, iz) = std::abs(acc[iz]);
      },
      progress, "propagation");
  (*used)["propagator"] = "rsd_direct_pairs";
  return Status::Ok();
}

}  // namespace

std::vector<std::complex<float>> PhasorFilter(const float* histogram, int bins, double bin_width_m,
                                              const PhasorPulse& pulse) {
  std::vector<cfloat> out;
  if (!FilterAll(histogram, 1, bins, bin_width_m, pulse, 1, &out).ok()) out.assign(bins, cfloat(0, 0));
  return out;
}

Result<Volume> PhasorMethod::Reconstruct(const Capture& capture, const ReconOptions& options,
                                         ReconSummary* summary) {
  UMBRA_ASSIGN_OR_RETURN(MethodRun run, MethodRun::Start(capture, options));
  auto& [timer, prep, threads] = run;
  const Bounds bounds = run.bounds(options);
  const int nz = MethodRun::voxels(options);
  nlohmann::json used = prep.used;

  // Confocal regular grids take the fast propagator.
  const Result<ConfocalCube> cube = run.ConfocalCubeIfGrid(/*bins_pow2=*/false);
  const double t_prep = timer.Lap();

  double spacing;
  if (cube.ok()) {
    spacing = std::max(cube->dx, cube->dy);
  } else {
    const double area = (bounds.xmax - bounds.xmin) * (bounds.ymax - bounds.ymin);
    const int points = std::max<int>(prep.geometry.sensor_points.size(), 1);
    spacing = std::sqrt(area / points);
  }
  PhasorPulse pulse;
  pulse.wavelength_m = options.wavelength_m > 0 ? options.wavelength_m : 4.0 * spacing;
  pulse.wavelength_m = std::max(pulse.wavelength_m, 3.0 * prep.time.bin_width_m());
  pulse.sigma_m = options.cycles * pulse.wavelength_m / 6.0;

  Volume vol;
  if (cube.ok()) {
    int ix0, iy0, iz0;
    Bounds lateral = bounds;
    vol = CubeVolume(*cube, lateral, &ix0, &iy0, &iz0);
    const Volume planes = Volume::Zeros(bounds, 1, 1, nz);
    vol.nz = nz;
    vol.z = planes.z;
    vol.values.assign(static_cast<size_t>(vol.nx) * vol.ny * nz, 0.0f);
    UMBRA_RETURN_IF_ERROR(ConfocalRsd(*cube, pulse, vol.z, ix0, iy0, threads, options.progress, &vol, &used));
  } else {
    const int nxy = MethodRun::voxels(options);
    vol = Volume::Zeros(bounds, nxy, nxy, nz);
    UMBRA_RETURN_IF_ERROR(PairRsd(prep, pulse, threads, options.progress, &vol, &used));
  }
  const double t_rsd = timer.Lap();
  if (summary) {
    summary->AddTiming("preprocess", t_prep);
    summary->AddTiming("propagation", t_rsd);
    run.Close(name(), summary);
    summary->used = used;
    summary->parameters = {{"wavelength_m", pulse.wavelength_m},
                           {"wavelength_source", options.wavelength_m > 0 ? "option" : "4x the wall spacing"},
                           {"cycles", options.cycles},
                           {"sigma_m", pulse.sigma_m},
                           {"depth_planes", nz}};
  }
  return vol;
}

}  // namespace umbra::recon
