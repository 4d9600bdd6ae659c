#include "recon/internal/lct.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/median.h"
#include "recon/internal/method_run.h"

namespace umbra::recon {

SparseRows LctResamplingOperator(int m) {
  SparseRows op, op_t;  // t -> v and its transpose v -> t
  op.row_start.push_back(0);
  const double inv_m = 1.0 / m;
  for (int i = 0; i < m; ++i) {
    std::map<int, double> row;
    // Fine samples x = i*m+1 .. (i+1)*m (1-based) of v, averaged into v-bin i.
    for (long x = static_cast<long>(i) * m + 1; x <= static_cast<long>(i + 1) * m; ++x) {
      const int c = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(x)))) - 1;
      row[std::min(c, m - 1)] += inv_m / std::sqrt(static_cast<double>(x));
    }
    for (const auto& [c, w] : row) {
      op.col.push_back(c);
      op.weight.push_back(static_cast<float>(w));
    }
    op.row_start.push_back(static_cast<int>(op.col.size()));
  }
  return op;
}

namespace {

// The transpose (rows become columns), so that resampling back gathers instead of scattering.
SparseRows Transpose(const SparseRows& op, int cols) {
  SparseRows t;
  t.row_start.assign(cols + 1, 0);
  for (int c : op.col) ++t.row_start[c + 1];
  for (int c = 0; c < cols; ++c) t.row_start[c + 1] += t.row_start[c];
  t.col.resize(op.col.size());
  t.weight.resize(op.col.size());
  std::vector<int> fill(t.row_start.begin(), t.row_start.end() - 1);
  for (int i = 0; i < op.rows(); ++i)
    for (int k = op.row_start[i]; k < op.row_start[i + 1]; ++k) {
      const int at = fill[op.col[k]]++;
      t.col[at] = i;
      t.weight[at] = op.weight[k];
    }
  return t;
}

}  // namespace

double LctSnrFromCapture(const PreparedCapture& prep, SnrPlan* plan_cache) {
  const TimeProfile& tp = prep.profile;
  if (!tp.signal_found) return 0.8;
  const int n = prep.num_measurements();
  const int len = tp.signal_last_bin - tp.signal_first_bin + 1;
  if (len < 8) return 0.8;
  const int hc = len / 2 + 1;
  SnrPlan own;
  SnrPlan& cached = plan_cache ? *plan_cache : own;
  if (!cached.plan || cached.len != len || cached.n != n) {
    cached.plan = FftPlan::Make(FftPlan::Kind::kR2C, {len}, 1, n);
    cached.len = len;
    cached.n = n;
  }
  if (!cached.plan) return 0.8;
  const FftPlan* plan = cached.plan.get();
  FftwBuffer<float> real(static_cast<size_t>(n) * len);
  FftwBuffer<cfloat> spec(static_cast<size_t>(n) * hc);
  const float floor = static_cast<float>(tp.floor_per_bin / n);
  for (int m = 0; m < n; ++m)
    for (int t = 0; t < len; ++t)
      real[static_cast<size_t>(m) * len + t] = prep.histogram(m)[tp.signal_first_bin + t] - floor;
  plan->Execute(real.data(), spec.data());
  std::vector<double> power(hc, 0.0);
  for (int k = 1; k < hc; ++k)
    for (int m = 0; m < n; ++m) power[k] += std::norm(spec[static_cast<size_t>(m) * hc + k]) / n;
  // Noise: white, measured where the IRF leaves no signal (the upper half of the band; Poisson noise
  // grows with the signal, so the floor's noise would underestimate it).
  const double white = Median(std::vector<double>(power.begin() + hc / 2, power.end()));
  if (!(white > 0)) return 100.0;
  double signal = 0;
  for (int k = 1; k < hc; ++k) signal += std::max(0.0, power[k] - white);
  return std::clamp(signal / (white * (hc - 1)), 0.01, 100.0);
}

Volume CubeVolume(const ConfocalCube& cube, const std::optional<Bounds>& bounds, int* ix0, int* iy0,
                  int* iz0) {
  auto range = [](double c0, double d, int n, double lo, double hi, int* first) {
    int a = 0, b = n;
    while (a < n && c0 + a * d < lo) ++a;
    while (b > a && c0 + (b - 1) * d > hi) --b;
    if (b <= a) {  // nothing inside: keep the nearest sample
      a = std::clamp(static_cast<int>(std::lround((0.5 * (lo + hi) - c0) / d)), 0, n - 1);
      b = a + 1;
    }
    *first = a;
    return b - a;
  };
  const double dz = cube.depth_per_bin();
  int nx = cube.nx, ny = cube.ny, nz = cube.bins;
  *ix0 = *iy0 = *iz0 = 0;
  if (bounds) {
    nx = range(cube.x0, cube.dx, cube.nx, bounds->xmin, bounds->xmax, ix0);
    ny = range(cube.y0, cube.dy, cube.ny, bounds->ymin, bounds->ymax, iy0);
    nz = range(0.5 * dz, dz, cube.bins, bounds->zmin, bounds->zmax, iz0);
  }
  Volume v;
  v.nx = nx;
  v.ny = ny;
  v.nz = nz;
  v.values.assign(static_cast<size_t>(nx) * ny * nz, 0.0f);
  for (int i = 0; i < nx; ++i) v.x.push_back(cube.x0 + (*ix0 + i) * cube.dx);
  for (int i = 0; i < ny; ++i) v.y.push_back(cube.y0 + (*iy0 + i) * cube.dy);
  for (int i = 0; i < nz; ++i) v.z.push_back((*iz0 + i + 0.5) * dz);
  return v;
}

struct LctMethod::Cache {
  int nx = 0, ny = 0, m = 0, threads = 0;
  double ax = 0, ay = 0, snr = 0;         // lateral spacing / max depth, and the Wiener constant of `inverse`
  SparseRows op, op_t;                    // t -> v and its transpose v -> t
  std::unique_ptr<FftPlan> forward;       // full r2c, for the kernel (nonzero everywhere)
  std::unique_ptr<PaddedFft3> transform;  // pruned, for the data (zero-padded, low corner read back)
  FftwBuffer<float> real;
  FftwBuffer<cfloat> spectrum, inverse;  // inverse: conj(K) / (|K|^2 + 1/snr) / N
};

LctMethod::LctMethod(Filter filter) : filter_(filter) {}
LctMethod::~LctMethod() = default;

Result<Volume> LctMethod::Reconstruct(const Capture& capture, const ReconOptions& options,
                                      ReconSummary* summary) {
  UMBRA_ASSIGN_OR_RETURN(MethodRun run, MethodRun::Start(capture, options));
  UMBRA_ASSIGN_OR_RETURN(ConfocalCube cube, ToConfocalCube(run.prep, /*bins_pow2=*/true));
  if (summary) summary->AddTiming("preprocess", run.timer.Lap());
  // Defaults from the capture: the signal's depth window, the Wiener SNR of its signal and noise.
  ReconOptions o = options;
  o.volume = run.bounds(options);
  if (o.snr_from_capture) o.snr = LctSnrFromCapture(run.prep, &snr_plan_);
  if (summary) summary->AddTiming("snr", run.timer.Lap());
  UMBRA_ASSIGN_OR_RETURN(Volume vol, ReconstructCube(cube, o, run.threads, summary));
  if (summary) {
    run.Close(name(), summary);
    summary->used["cube"] = cube.used;
    summary->parameters["snr_source"] = o.snr_from_capture ? "capture" : "option";
  }
  return vol;
}

Result<Volume> LctMethod::ReconstructCube(const ConfocalCube& cube, const ReconOptions& options, int threads,
                                          ReconSummary* summary) {
  StageTimer timer;
  ProgressCounter stages(options.progress, "lct", 4);  // setup, resample, fft, resample back

  const int nx = cube.nx, ny = cube.ny, m = cube.bins;
  const int px = 2 * nx, py = 2 * ny, pm = 2 * m;
  const double depth_max = m * cube.depth_per_bin();
  const double ax = cube.dx / depth_max, ay = cube.dy / depth_max;
  const std::vector<int> dims = {px, py, pm};
  const size_t nreal = FftPlan::RealSize(dims), ncomplex = FftPlan::ComplexSize(dims);

  Cache* c = cache_.get();
  const bool same_size = c && c->nx == nx && c->ny == ny && c->m == m && c->threads == threads;
  if (!same_size) {
    cache_ = std::make_unique<Cache>();
    c = cache_.get();
    c->nx = nx, c->ny = ny, c->m = m, c->threads = threads;
    c->op = LctResamplingOperator(m);
    c->op_t = Transpose(c->op, m);
    c->forward = FftPlan::Make(FftPlan::Kind::kR2C, dims, threads);
    c->transform = PaddedFft3::Make(nx, ny, m, threads);
    if (!c->forward || !c->transform) return InternalError("lct: FFTW could not plan the transforms");
    c->real = FftwBuffer<float>(nreal);
    c->spectrum = FftwBuffer<cfloat>(ncomplex);
    c->inverse = FftwBuffer<cfloat>(ncomplex);
  }
  const double snr = filter_ == Filter::kWiener ? options.snr : 0.0;  // 0: the adjoint
  if (!same_size || c->ax != ax || c->ay != ay || c->snr != snr) {
    // The light cone in (x, y, v): one sample per lateral offset at v = rho^2 / depth_max^2 (nearest bin).
    c->real.Zero();
    double norm2 = 0;
    for (int ix = 0; ix < px; ++ix)
      for (int iy = 0; iy < py; ++iy) {
        const double ox = (ix < nx ? ix : ix - px) * ax, oy = (iy < ny ? iy : iy - py) * ay;
        const long k = std::lround((ox * ox + oy * oy) * m);
        if (k < pm) {
          c->real[(static_cast<size_t>(ix) * py + iy) * pm + k] = 1.0f;
          norm2 += 1.0;
        }
      }
    const float scale = static_cast<float>(1.0 / std::sqrt(norm2));
    for (size_t i = 0; i < nreal; ++i) c->real[i] *= scale;
    c->forward->Execute(c->real.data(), c->inverse.data());
    const float inv_n = 1.0f / static_cast<float>(nreal);
    const bool wiener = filter_ == Filter::kWiener;
    const float inv_snr = wiener ? static_cast<float>(1.0 / snr) : 0.0f;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (long i = 0; i < static_cast<long>(ncomplex); ++i) {
      const cfloat k = c->inverse[i];
      c->inverse[i] = wiener ? std::conj(k) / (std::norm(k) + inv_snr) * inv_n : std::conj(k) * inv_n;
    }
    c->ax = ax, c->ay = ay, c->snr = snr;
  }
  const double t_setup = timer.Lap();
  stages.Add();

  // Radiometry and resampling into the padded array.
  const int power = filter_ == Filter::kAdjoint ? 0 : options.retroreflective ? 2 : 4;
  std::vector<float> falloff(m);
  for (int b = 0; b < m; ++b) falloff[b] = static_cast<float>(std::pow((b + 0.5) / m, power));
  // Only the low corner's columns are read by the pruned transform: their upper half must be zero.
  const SparseRows& op = c->op;
#pragma omp parallel for collapse(2) schedule(static) num_threads(threads)
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy) {
      const float* in = cube.column(ix, iy);
      float* out = c->real.data() + (static_cast<size_t>(ix) * py + iy) * pm;
      for (int i = 0; i < m; ++i) {
        float s = 0;
        for (int k = op.row_start[i]; k < op.row_start[i + 1]; ++k)
          s += op.weight[k] * in[op.col[k]] * falloff[op.col[k]];
        out[i] = s;
      }
      std::fill(out + m, out + pm, 0.0f);
    }
  const double t_resample = timer.Lap();
  stages.Add();

  c->transform->Forward(c->real.data(), c->spectrum.data());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long i = 0; i < static_cast<long>(ncomplex); ++i) c->spectrum[i] *= c->inverse[i];
  c->transform->Inverse(c->spectrum.data(), c->real.data());
  const double t_fft = timer.Lap();
  stages.Add();

  // Back from v to t with the transpose of the operator; positive part.
  int ix0, iy0, iz0;
  const SparseRows& op_t = c->op_t;
  Volume vol = CubeVolume(cube, options.volume, &ix0, &iy0, &iz0);
#pragma omp parallel for collapse(2) schedule(static) num_threads(threads)
  for (int ix = 0; ix < vol.nx; ++ix)
    for (int iy = 0; iy < vol.ny; ++iy) {
      const float* in = c->real.data() + (static_cast<size_t>(ix + ix0) * py + iy + iy0) * pm;
      for (int iz = 0; iz < vol.nz; ++iz) {
        const int b = iz + iz0;
        float s = 0;
        for (int k = op_t.row_start[b]; k < op_t.row_start[b + 1]; ++k) s += op_t.weight[k] * in[op_t.col[k]];
        vol.at(ix, iy, iz) = std::max(0.0f, s);
      }
    }
  const double t_back = timer.Lap();
  stages.Add();

  if (summary) {
    summary->AddTiming("setup", t_setup);
    summary->AddTiming("resample", t_resample);
    summary->AddTiming("fft", t_fft);
    summary->AddTiming("resample_back", t_back);
    summary->parameters = {{"padded_size", dims}, {"plans_reused", same_size}};
    if (filter_ == Filter::kWiener) {
      summary->parameters["snr"] = options.snr;
      summary->parameters["radiometry"] = options.retroreflective ? "z^2 (retroreflective)" : "z^4 (diffuse)";
    } else {
      summary->parameters["filter"] = "adjoint (backprojection)";
    }
  }
  return vol;
}

}  // namespace umbra::recon
