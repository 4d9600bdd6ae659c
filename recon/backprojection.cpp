#include "recon/internal/backprojection.h"

#include <cmath>
#include <vector>

#include "recon/internal/ellipsoid_sum.h"
#include "recon/internal/method_run.h"

namespace umbra::recon {

Volume Backproject(const PreparedCapture& prep, const Bounds& bounds, int nx, int ny, int nz, int threads,
                   const ProgressCallback& progress) {
  Volume vol = Volume::Zeros(bounds, nx, ny, nz);
  SumOverEllipsoids<float>(
      prep, vol, threads, [&](int m) { return prep.histogram(m); },
      [&](int ix, int iy, const std::vector<float>& acc) {
        std::copy(acc.begin(), acc.end(), &vol.values[vol.index(ix, iy, 0)]);
      },
      progress, "backprojection");
  return vol;
}

void FilterLaplacianZ(Volume* vol, double sigma, int threads) {
  const int nz = vol->nz;
  std::vector<float> kernel;
  const int radius = sigma > 0 ? static_cast<int>(std::ceil(3 * sigma)) : 0;
  for (int k = -radius; k <= radius; ++k)
    kernel.push_back(sigma > 0 ? static_cast<float>(std::exp(-0.5 * k * k / (sigma * sigma))) : 1.0f);
  float sum = 0;
  for (float k : kernel) sum += k;
  for (float& k : kernel) k /= sum;
  const int columns = vol->nx * vol->ny;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int c = 0; c < columns; ++c) {
    float* v = vol->values.data() + static_cast<size_t>(c) * nz;
    std::vector<float> smooth(nz, 0.0f);
    for (int iz = 0; iz < nz; ++iz) {
      float s = 0;
      for (int k = -radius; k <= radius; ++k) {
        const int j = std::clamp(iz + k, 0, nz - 1);
        s += kernel[k + radius] * v[j];
      }
      smooth[iz] = s;
    }
    for (int iz = 0; iz < nz; ++iz) {
      const float a = smooth[std::max(iz - 1, 0)], b = smooth[iz], d = smooth[std::min(iz + 1, nz - 1)];
      v[iz] = std::max(0.0f, -(a - 2 * b + d));
    }
  }
}

Volume ResampleZ(const Volume& in, const std::vector<double>& z) {
  Volume out;
  out.nx = in.nx, out.ny = in.ny, out.nz = static_cast<int>(z.size());
  out.x = in.x, out.y = in.y, out.z = z;
  out.values.assign(static_cast<size_t>(out.nx) * out.ny * out.nz, 0.0f);
  const double z0 = in.z.front(), dz = in.nz > 1 ? in.z[1] - in.z[0] : 1.0;
  const double dz_out = z.size() > 1 ? z[1] - z[0] : dz;
  for (int ix = 0; ix < in.nx; ++ix)
    for (int iy = 0; iy < in.ny; ++iy) {
      const float* src = &in.values[in.index(ix, iy, 0)];
      float* dst = &out.values[out.index(ix, iy, 0)];
      for (int k = 0; k < out.nz; ++k) {
        if (dz_out <= dz) {
          const double pos = std::clamp((z[k] - z0) / dz, 0.0, static_cast<double>(in.nz - 1));
          const int i0 = std::min(static_cast<int>(pos), in.nz - 2 < 0 ? 0 : in.nz - 2);
          const float f = static_cast<float>(pos - i0);
          dst[k] = in.nz > 1 ? (1 - f) * src[i0] + f * src[i0 + 1] : src[0];
        } else {
          const int a = std::max(0, static_cast<int>(std::ceil((z[k] - 0.5 * dz_out - z0) / dz)));
          const int b = std::min(in.nz - 1, static_cast<int>(std::floor((z[k] + 0.5 * dz_out - z0) / dz)));
          float m = 0.0f;
          for (int i = a; i <= b; ++i) m = std::max(m, src[i]);
          dst[k] = m;
        }
      }
    }
  return out;
}

Result<Volume> BackprojectionMethod::Reconstruct(const Capture& capture, const ReconOptions& options,
                                                 ReconSummary* summary) {
  UMBRA_ASSIGN_OR_RETURN(MethodRun run, MethodRun::Start(capture, options));
  auto& [timer, prep, threads] = run;
  const Bounds bounds = run.bounds(options);
  const int n = MethodRun::voxels(options);
  const Result<ConfocalCube> cube = run.ConfocalCubeIfGrid(/*bins_pow2=*/true);
  if (summary) summary->AddTiming("preprocess", timer.Lap());

  Volume vol;
  nlohmann::json params;
  const std::vector<double> planes = Volume::Zeros(bounds, 1, 1, n).z;
  if (cube.ok()) {
    // Light-cone backprojection on the scan grid at the native depth step, filtered there, then resampled.
    const double step =
        std::max(1.0, (planes.size() > 1 ? planes[1] - planes[0] : 0.0) / cube->depth_per_bin());
    // The LoG's reach beyond the planes is reconstructed too, so that its edges do not ring into them.
    ReconOptions o = options;
    o.volume = bounds;
    if (filtered_) {
      const double reach = (3 * options.log_sigma_voxels * step + 2) * cube->depth_per_bin();
      o.volume->zmin -= reach;
      o.volume->zmax += reach;
    }
    UMBRA_ASSIGN_OR_RETURN(Volume native, cone_->ReconstructCube(*cube, o, threads, summary));
    timer.Lap();  // the cone's own stages are in the summary already
    if (filtered_) FilterLaplacianZ(&native, options.log_sigma_voxels * step, threads);
    vol = ResampleZ(native, planes);
    params = {{"voxels", {vol.nx, vol.ny, vol.nz}},
              {"algorithm", "light-cone convolution (confocal planar)"}};
  } else {
    vol = Backproject(prep, bounds, n, n, n, threads, options.progress);
    if (summary) summary->AddTiming("backprojection", timer.Lap());
    if (filtered_) FilterLaplacianZ(&vol, options.log_sigma_voxels, threads);
    params = {{"voxels", {n, n, n}}, {"algorithm", "direct ellipsoidal summation"}};
  }
  if (summary) {
    summary->AddTiming(filtered_ ? "filter_and_resample" : "resample", timer.Lap());
    run.Close(name(), summary);
    if (cube.ok()) summary->used["cube"] = cube->used;
    summary->parameters = params;
    if (filtered_) summary->parameters["log_sigma_voxels"] = options.log_sigma_voxels;
  }
  return vol;
}

}  // namespace umbra::recon
