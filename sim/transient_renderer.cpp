#include "sim/transient_renderer.h"

#include <ceres/jet.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/thread_count.h"
#include "core/units.h"
#include "core/wall_legs.h"
#include "sim/internal/embree_scene.h"
#include "sim/internal/irf_kernel.h"
#include "sim/internal/render_kernel.h"

namespace umbra::sim {

Status RenderOptions::Validate() const {
  if (!(path_tolerance_bins > 0.0))
    return InvalidArgumentError("render options: path_tolerance_bins must be > 0");
  if (!(size_tolerance > 0.0)) return InvalidArgumentError("render options: size_tolerance must be > 0");
  if (max_subdivision_level < 0 || max_subdivision_level > 12)
    return InvalidArgumentError("render options: max_subdivision_level must be in [0, 12]");
  if (!std::isfinite(scale)) return InvalidArgumentError("render options: scale must be finite");
  if (threads < 0) return InvalidArgumentError("render options: threads must be >= 0");
  if (irf) UMBRA_RETURN_IF_ERROR(irf->Validate());
  return Status::Ok();
}

namespace {

// One element: a sub-triangle of face `face` whose vertices are barycentric combinations of the face's.
struct Element {
  int face = 0;
  Eigen::Matrix3d bary;  // row k: barycentric coordinates of element vertex k in the parent face
};

// Per-measurement data shared by the kernels.
std::vector<MeasurementPoint> MeasurementPoints(const ScanGeometry& g, const TimeAxis& time) {
  std::vector<MeasurementPoint> points(g.num_measurements());
  const double bw = time.bin_width_m();
  for (int m = 0; m < g.num_measurements(); ++m) {
    const MeasurementPair p = g.pair(m);
    MeasurementPoint& mp = points[m];
    mp.laser = p.laser;
    mp.sensor = p.sensor;
    mp.l = g.laser_points[p.laser];
    mp.s = g.sensor_points[p.sensor];
    mp.nl = g.laser_normals[p.laser];
    mp.ns = g.sensor_normals[p.sensor];
    mp.confocal = (mp.l - mp.s).squaredNorm() == 0.0;
    const double legs = WallLegsInTime(g, time, m);
    mp.bin_offset = (legs - time.path_start_m()) / bw;
    mp.inv_bin_width = 1.0 / bw;
  }
  return points;
}

// Subdivision level of each face: the path length must be linear to path_tolerance_bins and the element
// small against its distance to the wall points (module comment in transient_renderer.h).
std::vector<int> SubdivisionLevels(const Mesh& mesh, const ScanGeometry& g, const TimeAxis& time,
                                   const RenderOptions& options) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : g.laser_points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const auto& p : g.sensor_points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double bw = time.bin_width_m();
  std::vector<int> levels(mesh.num_faces(), 0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3i& t = mesh.faces[f];
    const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const double h = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
    // Lower bound of the distance from the triangle to any wall point: between the two bounding boxes.
    const Eigen::Vector3d tlo = a.cwiseMin(b).cwiseMin(c), thi = a.cwiseMax(b).cwiseMax(c);
    const Eigen::Vector3d gap = (lo - thi).cwiseMax(tlo - hi).cwiseMax(0.0);
    const double r = std::max(gap.norm(), 1e-3);
    // Linear-interpolation error of |x-l| + |x-s| (Hessian norm <= 2/r) on an element of size h: h^2 / r.
    const double h_path = std::sqrt(options.path_tolerance_bins * bw * r);
    const double h_size = options.size_tolerance * r;
    const double h_target = std::min(h_path, h_size);
    int level = 0;
    while (level < options.max_subdivision_level && h / (1 << level) > h_target) ++level;
    levels[f] = level;
  }
  return levels;
}

std::vector<Element> MakeElements(const Mesh& mesh, const std::vector<int>& levels) {
  std::vector<Element> elements;
  size_t count = 0;
  for (int level : levels) count += size_t{1} << (2 * level);
  elements.reserve(count);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int n = 1 << levels[f];
    auto bary = [n](int i, int j) {
      return Eigen::RowVector3d(1.0 - double(i + j) / n, double(i) / n, double(j) / n);
    };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i) {
        Element up{f, Eigen::Matrix3d()};
        up.bary << bary(i, j), bary(i + 1, j), bary(i, j + 1);
        elements.push_back(up);
        if (i + j + 2 <= n) {
          Element down{f, Eigen::Matrix3d()};
          down.bary << bary(i + 1, j), bary(i + 1, j + 1), bary(i, j + 1);
          elements.push_back(down);
        }
      }
  }
  return elements;
}

// Albedo at the element centroid, and d(albedo)/d(parameter) for the gradient.
double ElementAlbedo(const Mesh& mesh, const Element& e) {
  if (!mesh.face_albedo.empty()) return mesh.face_albedo[e.face];
  if (!mesh.vertex_albedo.empty()) {
    const Eigen::Vector3d w = e.bary.colwise().mean().transpose();
    const Eigen::Vector3i& t = mesh.faces[e.face];
    return w[0] * mesh.vertex_albedo[t[0]] + w[1] * mesh.vertex_albedo[t[1]] +
           w[2] * mesh.vertex_albedo[t[2]];
  }
  return mesh.albedo;
}

bool IsLambertian(const Material& m) { return m.brdf == BrdfModel::kLambertian || m.specular == 0.0; }

}  // namespace

struct TransientRenderer::Impl {
  EmbreeScene embree;
  // Visibility of every element from every laser and every sensor point (1 visible, 0 occluded).
  std::vector<float> laser_visibility;   // [laser point][element]
  std::vector<float> sensor_visibility;  // [sensor point][element]
  bool shared_visibility = false;        // confocal: the sensor table is the laser table
};

TransientRenderer::TransientRenderer(RenderOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()) {}
TransientRenderer::~TransientRenderer() = default;
TransientRenderer::TransientRenderer(TransientRenderer&&) noexcept = default;
TransientRenderer& TransientRenderer::operator=(TransientRenderer&&) noexcept = default;

namespace {

struct Prepared {
  std::vector<MeasurementPoint> points;
  std::vector<Element> elements;
  IrfKernel irf;
  bool convolve = false;
};

Status Prepare(const Mesh& mesh, const RenderOptions& options, const Capture& capture, Prepared* prep) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_RETURN_IF_ERROR(capture.geometry.Validate());
  UMBRA_RETURN_IF_ERROR(capture.time.Validate());
  UMBRA_RETURN_IF_ERROR(mesh.Validate());
  prep->points = MeasurementPoints(capture.geometry, capture.time);
  prep->elements = MakeElements(mesh, SubdivisionLevels(mesh, capture.geometry, capture.time, options));
  prep->convolve = false;
  if (options.convolve_irf) {
    const Irf* irf = options.irf            ? &*options.irf
                     : capture.sensor_model ? &capture.sensor_model->irf
                                            : nullptr;
    if (!irf) return InvalidArgumentError("render: convolve_irf needs options.irf or a capture sensor model");
    prep->irf = IrfKernel::Make(*irf, SecondsToPicoseconds(capture.time.bin_width_s));
    prep->convolve = !prep->irf.identity();
  }
  return Status::Ok();
}

// Element vertex positions from the current mesh.
template <typename T = double>
void ElementVertices(const Mesh& mesh, const Element& e, Eigen::Matrix<double, 3, 3>* u) {
  const Eigen::Vector3i& t = mesh.faces[e.face];
  for (int k = 0; k < 3; ++k)
    u->col(k) = e.bary(k, 0) * mesh.vertices[t[0]] + e.bary(k, 1) * mesh.vertices[t[1]] +
                e.bary(k, 2) * mesh.vertices[t[2]];
}

void ComputeVisibility(const Mesh& mesh, const Prepared& prep, const ScanGeometry& g, int threads,
                       TransientRenderer::Impl* impl, Status* status) {
  *status = impl->embree.Build(mesh);
  if (!status->ok()) return;
  const int ne = static_cast<int>(prep.elements.size());
  std::vector<Eigen::Vector3d> centroids(ne);
  for (int e = 0; e < ne; ++e) {
    Eigen::Matrix3d u;
    ElementVertices(mesh, prep.elements[e], &u);
    centroids[e] = u.rowwise().mean();
  }
  auto table = [&](const std::vector<Eigen::Vector3d>& points, std::vector<float>* out) {
    const int np = static_cast<int>(points.size());
    out->assign(static_cast<size_t>(np) * ne, 1.0f);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int p = 0; p < np; ++p)
      for (int e = 0; e < ne; ++e)
        (*out)[static_cast<size_t>(p) * ne + e] =
            impl->embree.Occluded(centroids[e], points[p]) ? 0.0f : 1.0f;
  };
  table(g.laser_points, &impl->laser_visibility);
  impl->shared_visibility = g.laser_points == g.sensor_points;
  if (!impl->shared_visibility) table(g.sensor_points, &impl->sensor_visibility);
}

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The figures of one render (or gradient) that started at `t0`.
void FillSummary(std::chrono::steady_clock::time_point t0, const Mesh& mesh, int elements, int measurements,
                 int threads, const Communicator& comm, double communication_s, RenderSummary* summary) {
  summary->seconds = SecondsSince(t0);
  summary->contributions = static_cast<double>(elements) * measurements;
  summary->triangles = mesh.num_faces();
  summary->elements = elements;
  summary->measurements = measurements;
  summary->threads = threads;
  summary->ranks = comm.size();
  summary->communication_s = communication_s;
}

// The ranks that share a render: the options' communicator, else the process's default.
Communicator& RenderCommunicator(const RenderOptions& options) {
  return options.communicator ? *options.communicator : DefaultCommunicator();
}

}  // namespace

Status TransientRenderer::Render(const Mesh& mesh, Capture* capture, RenderSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  Prepared prep;
  UMBRA_RETURN_IF_ERROR(Prepare(mesh, options_, *capture, &prep));
  const int threads = ResolveThreadCount(options_.threads);
  const int nm = capture->num_measurements();
  const int bins = capture->time.bins;
  const int ne = static_cast<int>(prep.elements.size());
  capture->histograms.assign(static_cast<size_t>(nm) * bins, 0.0f);
  // This rank's measurements; the histogram rows are independent, so the split changes no value.
  Communicator& comm = RenderCommunicator(options_);
  const std::vector<IndexRange> shares = Partitions(nm, comm.size());
  const IndexRange mine = shares[comm.rank()];

  if (options_.visibility) {
    Status st;
    ComputeVisibility(mesh, prep, capture->geometry, threads, impl_.get(), &st);
    UMBRA_RETURN_IF_ERROR(st);
  }
  const float* vis_l = options_.visibility ? impl_->laser_visibility.data() : nullptr;
  const float* vis_s = options_.visibility ? (impl_->shared_visibility ? impl_->laser_visibility.data()
                                                                       : impl_->sensor_visibility.data())
                                           : nullptr;

  // Element data, structure of arrays in float for the Lambertian fast path.
  ElementArrays arrays;
  arrays.Resize(ne);
  std::vector<double> albedo(ne);
  for (int e = 0; e < ne; ++e) {
    Eigen::Matrix3d u;
    ElementVertices(mesh, prep.elements[e], &u);
    albedo[e] = ElementAlbedo(mesh, prep.elements[e]);
    arrays.Set(e, u, albedo[e]);
  }
  const bool lambertian = IsLambertian(mesh.material) && options_.float_kernel;
  const double scale = options_.scale;
  double total_energy = 0.0;

#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) reduction(+ : total_energy)
  for (int m = static_cast<int>(mine.begin); m < static_cast<int>(mine.end); ++m) {
    const MeasurementPoint& mp = prep.points[m];
    std::vector<double> h(bins, 0.0);
    const float* vl = vis_l ? vis_l + static_cast<size_t>(mp.laser) * ne : nullptr;
    const float* vs = vis_s ? vis_s + static_cast<size_t>(mp.sensor) * ne : nullptr;
    if (lambertian) {
      RenderLambertianFast(arrays, mp, vl, vs, bins, h.data());
    } else {
      for (int e = 0; e < ne; ++e) {
        const double v = (vl ? vl[e] : 1.0) * (vs ? vs[e] : 1.0);
        if (v == 0.0) continue;
        Eigen::Matrix3d u;
        ElementVertices(mesh, prep.elements[e], &u);
        ShadeElement<double>(u.col(0), u.col(1), u.col(2), albedo[e], mesh.material, mp, bins,
                             [&](int b, double df, double w, double) { h[b] += v * w * df; });
      }
    }
    double sum = 0.0;
    for (double v : h) sum += v;
    total_energy += sum;
    std::span<float> out = capture->histogram(m);
    if (prep.convolve) {
      std::vector<double> conv(bins);
      prep.irf.Apply<double>(h, conv);
      h.swap(conv);
    }
    for (int b = 0; b < bins; ++b) out[b] = static_cast<float>(scale * h[b]);
  }

  double communication_s = 0.0;
  if (comm.size() > 1) {
    const auto tc = std::chrono::steady_clock::now();
    const std::vector<float> local(capture->histograms.begin() + mine.begin * bins,
                                   capture->histograms.begin() + mine.end * bins);
    AllGatherRanges<float>(comm, local, shares, bins, capture->histograms);
    total_energy = OrderedSum(comm, total_energy);
    communication_s = SecondsSince(tc);
  }
  if (summary) {
    FillSummary(t0, mesh, ne, nm, threads, comm, communication_s, summary);
    summary->total_energy = total_energy;
  }
  return Status::Ok();
}

Status TransientRenderer::RenderWithGradient(const Mesh& mesh, const Capture& capture,
                                             const std::vector<float>& dL_dH,
                                             std::vector<Eigen::Vector3d>* dL_dvertices,
                                             std::vector<double>* dL_dalbedo, RenderSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  Prepared prep;
  UMBRA_RETURN_IF_ERROR(Prepare(mesh, options_, capture, &prep));
  const int threads = ResolveThreadCount(options_.threads);
  const int nm = capture.num_measurements();
  const int bins = capture.time.bins;
  const int ne = static_cast<int>(prep.elements.size());
  if (dL_dH.size() != static_cast<size_t>(nm) * bins)
    return InvalidArgumentError(
        fmt::format("render gradient: dL_dH has {} values, expected {} x {}", dL_dH.size(), nm, bins));
  if (options_.visibility) {
    Status st;
    ComputeVisibility(mesh, prep, capture.geometry, threads, impl_.get(), &st);
    UMBRA_RETURN_IF_ERROR(st);
  }

  // Back through scale and IRF: dL/dH_raw = scale * K^T dL/dH.
  std::vector<double> g(dL_dH.size());
  for (int m = 0; m < nm; ++m) {
    std::span<const float> in(dL_dH.data() + static_cast<size_t>(m) * bins, bins);
    std::span<double> out(g.data() + static_cast<size_t>(m) * bins, bins);
    if (prep.convolve) {
      std::vector<double> tmp(in.begin(), in.end());
      prep.irf.ApplyAdjoint<double>(tmp, out);
    } else {
      std::copy(in.begin(), in.end(), out.begin());
    }
    for (double& v : out) v *= options_.scale;
  }

  // Per (element, measurement): the weight W and its gradient with respect to the element's nine vertex
  // coordinates (by hand for Lambertian surfaces, dual numbers for glossy ones), the bin fractions F_b with
  // their derivatives with respect to the three vertex path lengths p_k (dual numbers), and
  // dL/du = (sum_b g_b F_b) dW/du + sum_k (sum_b g_b W dF_b/dp_k) dp_k/du.
  using Jet = ceres::Jet<double, 9>;
  using Jet3 = ceres::Jet<double, 3>;
  const bool lambertian = IsLambertian(mesh.material);
  std::vector<Eigen::Matrix<double, 9, 1>> d_elem(ne, Eigen::Matrix<double, 9, 1>::Zero());
  std::vector<double> d_alb(ne, 0.0);
  const float* vis_l = options_.visibility ? impl_->laser_visibility.data() : nullptr;
  const float* vis_s = options_.visibility ? (impl_->shared_visibility ? impl_->laser_visibility.data()
                                                                       : impl_->sensor_visibility.data())
                                           : nullptr;
  // This rank's elements, in whole blocks of the fast adjoint: an element's gradient sums over all
  // measurements in the same order whatever the split, so the gathered gradient is that of one process.
  constexpr int kBlock = 64;
  Communicator& comm = RenderCommunicator(options_);
  const std::vector<IndexRange> shares = Partitions(ne, comm.size(), kBlock);
  const IndexRange mine = shares[comm.rank()];

  // One (element, measurement) pair with the generic kernel, adding into acc / acc_alb.
  auto generic = [&](int e, int m, const Eigen::Matrix3d& u, double rho, Eigen::Matrix<double, 9, 1>* acc,
                     double* acc_alb) {
    const MeasurementPoint& mp = prep.points[m];
    const double v = (vis_l ? vis_l[static_cast<size_t>(mp.laser) * ne + e] : 1.0) *
                     (vis_s ? vis_s[static_cast<size_t>(mp.sensor) * ne + e] : 1.0);
    if (v == 0.0) return;
    double w, w_per_albedo;
    Eigen::Matrix<double, 9, 1> dw;
    if (lambertian) {
      if (!LambertianWeightGradient(u.col(0), u.col(1), u.col(2), rho, mp, &w, &w_per_albedo, &dw)) return;
    } else {
      Eigen::Matrix<Jet, 3, 1> uj[3];
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) uj[k][c] = Jet(u(c, k), 3 * k + c);
      Jet wj, wpa;
      if (!ElementWeight<Jet>(uj[0], uj[1], uj[2], Jet(rho), mesh.material, mp, &wj, &wpa)) return;
      w = wj.a;
      w_per_albedo = wpa.a;
      dw = wj.v;
    }
    const double* gm = g.data() + static_cast<size_t>(m) * bins;
    double sum_gf = 0.0;
    Eigen::Vector3d sum_gdf = Eigen::Vector3d::Zero();
    SplatTriangle<Jet3>(Jet3(PathInBins<double>(u.col(0), mp), 0), Jet3(PathInBins<double>(u.col(1), mp), 1),
                        Jet3(PathInBins<double>(u.col(2), mp), 2), bins, [&](int b, const Jet3& f) {
                          sum_gf += gm[b] * f.a;
                          sum_gdf += gm[b] * f.v;
                        });
    if (sum_gf == 0.0 && sum_gdf.isZero()) return;
    *acc += v * sum_gf * dw;
    for (int k = 0; k < 3; ++k) acc->segment<3>(3 * k) += (v * w * sum_gdf[k]) * PathGradient(u.col(k), mp);
    *acc_alb += v * sum_gf * w_per_albedo;
  };

  if (lambertian && options_.fast_adjoint) {
    // Hand-written adjoint over blocks of elements (render_kernel.h), the generic kernel for the rare wide
    // (element, measurement) pairs.
    AdjointArrays arrays;
    arrays.Resize(ne);
    for (int e = 0; e < ne; ++e) {
      Eigen::Matrix3d u;
      ElementVertices(mesh, prep.elements[e], &u);
      arrays.Set(e, u, ElementAlbedo(mesh, prep.elements[e]));
    }
    const int stride = AdjointRowStride(bins);
    std::vector<double> gp(static_cast<size_t>(nm) * stride, 0.0);
    for (int m = 0; m < nm; ++m)
      std::copy_n(g.data() + static_cast<size_t>(m) * bins, bins,
                  gp.data() + static_cast<size_t>(m) * stride + kAdjointPad);
    // The share starts on a block boundary unless it is empty (then begin = end and no block is left).
    const int first = static_cast<int>((mine.begin + kBlock - 1) / kBlock);
    const int last = static_cast<int>((mine.end + kBlock - 1) / kBlock);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int blk = first; blk < last; ++blk) {
      const int begin = blk * kBlock, count = std::min(kBlock, ne - begin);
      std::vector<double> sums(static_cast<size_t>(kAdjointSums) * count, 0.0);
      std::vector<std::pair<int, int>> fallback;
      LambertianAdjoint(arrays, begin, count, prep.points.data(), nm, gp.data(), bins, vis_l, vis_s, ne,
                        sums.data(), &fallback);
      for (int i = 0; i < count; ++i) {
        const int e = begin + i;
        Eigen::Matrix3d u;
        ElementVertices(mesh, prep.elements[e], &u);
        double s[kAdjointSums];
        for (int j = 0; j < kAdjointSums; ++j) s[j] = sums[static_cast<size_t>(j) * count + i];
        LambertianAdjointToVertices(u, s, &d_elem[e], &d_alb[e]);
      }
      for (const auto& [e, m] : fallback) {
        Eigen::Matrix3d u;
        ElementVertices(mesh, prep.elements[e], &u);
        generic(e, m, u, arrays.rho[e], &d_elem[e], &d_alb[e]);
      }
    }
  } else {
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (int e = static_cast<int>(mine.begin); e < static_cast<int>(mine.end); ++e) {
      Eigen::Matrix3d u;
      ElementVertices(mesh, prep.elements[e], &u);
      const double rho = ElementAlbedo(mesh, prep.elements[e]);
      for (int m = 0; m < nm; ++m) generic(e, m, u, rho, &d_elem[e], &d_alb[e]);
    }
  }

  double communication_s = 0.0;
  if (comm.size() > 1) {
    const auto tc = std::chrono::steady_clock::now();
    constexpr int kPerElement = 10;  // nine vertex coordinates and the albedo
    std::vector<double> local(static_cast<size_t>(mine.size()) * kPerElement);
    for (long e = mine.begin; e < mine.end; ++e) {
      double* out = local.data() + (e - mine.begin) * kPerElement;
      std::copy_n(d_elem[e].data(), 9, out);
      out[9] = d_alb[e];
    }
    std::vector<double> all(static_cast<size_t>(ne) * kPerElement);
    AllGatherRanges<double>(comm, local, shares, kPerElement, all);
    for (int e = 0; e < ne; ++e) {
      std::copy_n(all.data() + static_cast<size_t>(e) * kPerElement, 9, d_elem[e].data());
      d_alb[e] = all[static_cast<size_t>(e) * kPerElement + 9];
    }
    communication_s = SecondsSince(tc);
  }

  // Chain rule to the mesh parameters, in element order (deterministic).
  if (dL_dvertices) {
    dL_dvertices->assign(mesh.num_vertices(), Eigen::Vector3d::Zero());
    for (int e = 0; e < ne; ++e) {
      const Element& el = prep.elements[e];
      const Eigen::Vector3i& t = mesh.faces[el.face];
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) (*dL_dvertices)[t[j]] += el.bary(k, j) * d_elem[e].segment<3>(3 * k);
    }
  }
  if (dL_dalbedo) {
    if (!mesh.face_albedo.empty()) {
      dL_dalbedo->assign(mesh.num_faces(), 0.0);
      for (int e = 0; e < ne; ++e) (*dL_dalbedo)[prep.elements[e].face] += d_alb[e];
    } else if (!mesh.vertex_albedo.empty()) {
      dL_dalbedo->assign(mesh.num_vertices(), 0.0);
      for (int e = 0; e < ne; ++e) {
        const Element& el = prep.elements[e];
        const Eigen::Vector3d w = el.bary.colwise().mean().transpose();
        for (int j = 0; j < 3; ++j) (*dL_dalbedo)[mesh.faces[el.face][j]] += w[j] * d_alb[e];
      }
    } else {
      double s = 0.0;
      for (double v : d_alb) s += v;
      dL_dalbedo->assign(1, s);
    }
  }
  if (summary) FillSummary(t0, mesh, ne, nm, threads, comm, communication_s, summary);
  return Status::Ok();
}

Status RenderTransients(const Mesh& mesh, const RenderOptions& options, Capture* capture,
                        RenderSummary* summary) {
  TransientRenderer renderer(options);
  return renderer.Render(mesh, capture, summary);
}

}  // namespace umbra::sim
