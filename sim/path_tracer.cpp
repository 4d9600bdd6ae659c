#include "sim/path_tracer.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/thread_count.h"
#include "core/units.h"
#include "core/wall_legs.h"
#include "sim/internal/embree_scene.h"
#include "sim/internal/render_kernel.h"
#include "sim/rng.h"
#include "sim/sensor_response.h"

namespace umbra::sim {

Status PathTracerOptions::Validate() const {
  if (max_bounces < 3) return InvalidArgumentError("path tracer: max_bounces must be at least 3");
  if (min_bounces < 3 || min_bounces > max_bounces)
    return InvalidArgumentError("path tracer: min_bounces must be in [3, max_bounces]");
  if (samples_per_laser_point <= 0)
    return InvalidArgumentError("path tracer: samples_per_laser_point must be > 0");
  if (threads < 0) return InvalidArgumentError("path tracer: threads must be >= 0");
  return Status::Ok();
}

namespace {

constexpr std::int64_t kBlock = 4096;  // subpaths per block (one random stream each)
constexpr int kWave = 64;              // blocks computed in parallel, then summed in block order

struct Surface {
  Eigen::Vector3d x, n;
  double albedo = 1.0;
};

// BRDF of the mesh's material for unit directions toward the light (wi) and the viewer (wo).
double Brdf(const Material& m, double albedo, const Eigen::Vector3d& n, const Eigen::Vector3d& wi,
            const Eigen::Vector3d& wo) {
  const bool glossy = !(m.brdf == BrdfModel::kLambertian || m.specular == 0.0);
  double f = albedo * (glossy ? 1.0 - m.specular : 1.0) / kPi;
  if (glossy) f += m.specular * GlossyLobe<double>(m, n, wi, wo, n.dot(wi), n.dot(wo));
  return f;
}

double AlbedoAt(const Mesh& mesh, int face, double u, double v) {
  if (!mesh.face_albedo.empty()) return mesh.face_albedo[face];
  if (!mesh.vertex_albedo.empty()) {
    const Eigen::Vector3i& t = mesh.faces[face];
    return (1 - u - v) * mesh.vertex_albedo[t[0]] + u * mesh.vertex_albedo[t[1]] +
           v * mesh.vertex_albedo[t[2]];
  }
  return mesh.albedo;
}

// Cosine-weighted direction about n.
Eigen::Vector3d CosineDirection(const Eigen::Vector3d& n, Rng& rng) {
  const double u1 = rng.Uniform(), u2 = rng.Uniform();
  const double r = std::sqrt(u1), phi = 2.0 * kPi * u2;
  const Eigen::Vector3d a = std::abs(n.x()) > 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d t = n.cross(a).normalized(), b = n.cross(t);
  return (r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0, 1.0 - u1)) * n)
      .normalized();
}

}  // namespace

Status PathTraceTransients(const Mesh& mesh, const PathTracerOptions& options, Capture* capture,
                           PathTracerSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_RETURN_IF_ERROR(mesh.Validate());
  UMBRA_RETURN_IF_ERROR(capture->geometry.Validate());
  UMBRA_RETURN_IF_ERROR(capture->time.Validate());
  if (mesh.num_faces() == 0) return InvalidArgumentError("path tracer: the mesh has no faces");
  EmbreeScene scene;
  UMBRA_RETURN_IF_ERROR(scene.Build(mesh));
  const ScanGeometry& g = capture->geometry;
  const TimeAxis& time = capture->time;
  const int bins = time.bins, nm = capture->num_measurements();
  const int threads = ResolveThreadCount(options.threads);

  // Face areas for sampling the first scene vertex by area.
  std::vector<double> cdf(mesh.num_faces());
  double area = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) cdf[f] = (area += mesh.face_area(f));
  for (double& c : cdf) c /= area;

  // Measurements grouped by laser point.
  std::vector<std::vector<int>> by_laser(g.laser_points.size());
  for (int m = 0; m < nm; ++m) by_laser[g.pair(m).laser].push_back(m);
  const double inv_bw = 1.0 / time.bin_width_m();
  std::vector<double> total(static_cast<size_t>(nm) * bins, 0.0);
  const std::int64_t n = options.samples_per_laser_point;
  const std::int64_t blocks = (n + kBlock - 1) / kBlock;
  std::int64_t shadow_rays = 0;
  ProgressCounter blocks_done(options.progress, "path tracing", static_cast<long>(blocks * by_laser.size()));

  for (size_t li = 0; li < by_laser.size(); ++li) {
    const std::vector<int>& ms = by_laser[li];
    if (ms.empty()) continue;
    const Eigen::Vector3d l = g.laser_points[li], nl = g.laser_normals[li];
    const int nms = static_cast<int>(ms.size());
    std::vector<double> offsets(nms);  // (legs - path start) in bins, per measurement of this laser
    for (int k = 0; k < nms; ++k) {
      const double legs = WallLegsInTime(g, time, ms[k]);
      offsets[k] = (legs - time.path_start_m()) * inv_bw;
    }
    for (std::int64_t wave = 0; wave < blocks; wave += kWave) {
      const int in_wave = static_cast<int>(std::min<std::int64_t>(kWave, blocks - wave));
      std::vector<std::vector<double>> acc(in_wave);
      std::vector<std::int64_t> rays(in_wave, 0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
      for (int w = 0; w < in_wave; ++w) {
        const std::int64_t block = wave + w;
        std::vector<double>& h = acc[w];
        h.assign(static_cast<size_t>(nms) * bins, 0.0);
        Rng rng(options.seed, (static_cast<std::uint64_t>(li) << 32) + static_cast<std::uint64_t>(block));
        const std::int64_t first = block * kBlock, last = std::min(n, first + kBlock);
        for (std::int64_t i = first; i < last; ++i) {
          // First scene vertex: stratified over the total area, uniform inside the chosen face.
          const double u = (static_cast<double>(i) + rng.Uniform()) / static_cast<double>(n);
          const int f = static_cast<int>(std::min<std::ptrdiff_t>(
              std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), mesh.num_faces() - 1));
          double b1 = rng.Uniform(), b2 = rng.Uniform();
          if (b1 + b2 > 1.0) b1 = 1.0 - b1, b2 = 1.0 - b2;
          const Eigen::Vector3i& t = mesh.faces[f];
          Surface sx{
              (1 - b1 - b2) * mesh.vertices[t[0]] + b1 * mesh.vertices[t[1]] + b2 * mesh.vertices[t[2]],
              mesh.face_normal(f), AlbedoAt(mesh, f, b1, b2)};
          const Eigen::Vector3d dl = sx.x - l;
          const double r1 = dl.norm();
          const double cl = nl.dot(dl) / r1, ci = -sx.n.dot(dl) / r1;
          if (!(cl > 0.0) || !(ci > 0.0)) continue;
          ++rays[w];
          if (scene.Occluded(sx.x, l)) continue;
          // Throughput: radiant intensity cos(l), cos(x_in) / r^2, divided by the area density 1 / A.
          double beta = area * cl * ci / (r1 * r1);
          double path = r1;
          Eigen::Vector3d wi = -dl / r1;
          const Material& material = mesh.material;
          // The walk beyond the first vertex draws from its own stream per path, so a path is the same
          // whatever max_bounces cut off the paths before it (min/max_bounces split one estimate exactly).
          Rng walk(options.seed ^ 0x5bd1e9955bd1e995ull,
                   (static_cast<std::uint64_t>(li) << 32) + static_cast<std::uint64_t>(i));
          for (int bounce = 3; bounce <= options.max_bounces; ++bounce) {
            // Next-event estimation to every sensor point of this laser.
            for (int k = 0; k < (bounce >= options.min_bounces ? nms : 0); ++k) {
              const int mpair = g.pair(ms[k]).sensor;
              const Eigen::Vector3d& s = g.sensor_points[mpair];
              const Eigen::Vector3d ds = s - sx.x;
              const double r2 = ds.norm();
              const Eigen::Vector3d wo = ds / r2;
              const double co = sx.n.dot(wo), cs = -g.sensor_normals[mpair].dot(wo);
              if (!(co > 0.0) || !(cs > 0.0)) continue;
              const double bin_f = (path + r2) * inv_bw + offsets[k];
              if (!(bin_f >= 0.0) || !(bin_f < bins)) continue;
              ++rays[w];
              if (scene.Occluded(sx.x, s)) continue;
              const double contribution =
                  beta * Brdf(material, sx.albedo, sx.n, wi, wo) * co * cs / (r2 * r2);
              h[static_cast<size_t>(k) * bins + static_cast<int>(bin_f)] += contribution;
            }
            if (bounce == options.max_bounces) break;
            // Continue by cosine-weighted sampling: beta *= f cos / (cos / pi).
            const Eigen::Vector3d dir = CosineDirection(sx.n, walk);
            beta *= Brdf(material, sx.albedo, sx.n, wi, dir) * kPi;
            EmbreeScene::Hit hit;
            ++rays[w];
            if (!scene.Intersect(sx.x, dir, 1e-6 + 1e-5 * path, &hit)) break;
            const Eigen::Vector3d n_hit = mesh.face_normal(hit.face);
            if (!(n_hit.dot(-dir) > 0.0)) break;  // back faces absorb (the fast model's one-sided surfaces)
            sx.x = sx.x + hit.distance * dir;
            sx.n = n_hit;
            sx.albedo = AlbedoAt(mesh, hit.face, hit.u, hit.v);
            path += hit.distance;
            wi = -dir;
          }
        }
        blocks_done.Add();
      }
      for (int w = 0; w < in_wave; ++w) {
        for (int k = 0; k < nms; ++k)
          for (int b = 0; b < bins; ++b)
            total[static_cast<size_t>(ms[k]) * bins + b] += acc[w][static_cast<size_t>(k) * bins + b];
        shadow_rays += rays[w];
      }
    }
  }
  capture->histograms.resize(total.size());
  const double inv_n = 1.0 / static_cast<double>(n);
  for (size_t i = 0; i < total.size(); ++i) capture->histograms[i] = static_cast<float>(total[i] * inv_n);
  if (summary) {
    summary->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary->paths = n * static_cast<std::int64_t>(by_laser.size());
    summary->shadow_rays = shadow_rays;
  }
  return Status::Ok();
}

}  // namespace umbra::sim
