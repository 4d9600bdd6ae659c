// Internal to the renderer: the per (element, measurement) kernel of the three-bounce model, generic in
// the scalar type (double for glossy BRDFs, ceres::Jet for derivatives) and a float structure-of-arrays fast
// path for Lambertian surfaces. Both implement the same formula (transient_renderer.h); tests compare them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/mesh.h"
#include "core/units.h"

namespace umbra::sim {

struct MeasurementPoint {
  int laser = 0, sensor = 0;
  Eigen::Vector3d l, s, nl, ns;
  bool confocal = false;
  double bin_offset = 0.0;     // (wall legs - path start) in bins
  double inv_bin_width = 1.0;  // 1 / bin width in metres
};

// The distribution of a linear function over a triangle whose vertex values are p0 <= p1 <= p2 has a
// piecewise-linear density (rising on [p0, p1], falling on [p1, p2]); its CDF at x:
template <typename T>
T TriangleCdf(const T& x, const T& p0, const T& p1, const T& p2, const T& k1, const T& k2) {
  if (x <= p1) return (x - p0) * (x - p0) * k1;
  return T(1.0) - (p2 - x) * (p2 - x) * k2;
}

// Spreads unit mass distributed as above over integer bins [0, bins); calls sink(bin, fraction).
template <typename T, typename Sink>
void SplatTriangle(T p0, T p1, T p2, int bins, Sink&& sink) {
  using std::swap;
  auto val = [](const T& x) -> double {
    if constexpr (std::is_arithmetic_v<T>)
      return static_cast<double>(x);
    else
      return x.a;
  };
  if (val(p0) > val(p1)) swap(p0, p1);
  if (val(p1) > val(p2)) swap(p1, p2);
  if (val(p0) > val(p1)) swap(p0, p1);
  const double a = val(p0), c = val(p2);
  if (!(c >= 0.0) || !(a < bins)) return;
  const int b0 = a < 0.0 ? -1 : static_cast<int>(a);
  const int b2 = c >= bins ? bins : static_cast<int>(c);
  if (b0 == b2) {
    sink(b0, T(1.0));
    return;
  }
  const T span = p2 - p0;
  const double d1 = val(p1) - a, d2 = c - val(p1);
  const T k1 = d1 > 0.0 ? T(1.0) / (span * (p1 - p0)) : T(0.0);
  const T k2 = d2 > 0.0 ? T(1.0) / (span * (p2 - p1)) : T(0.0);
  const int lo = std::max(b0, 0), hi = std::min(b2, bins - 1);
  T prev = b0 < 0 ? TriangleCdf(T(0.0), p0, p1, p2, k1, k2) : T(0.0);
  for (int b = lo; b <= hi; ++b) {
    const T next = b == b2 ? T(1.0) : TriangleCdf(T(double(b + 1)), p0, p1, p2, k1, k2);
    sink(b, next - prev);
    prev = next;
  }
}

// Glossy lobes of core/mesh.h Material, for unit directions to the light (wi) and the viewer (wo).
template <typename T>
T GlossyLobe(const Material& m, const Eigen::Matrix<T, 3, 1>& n, const Eigen::Matrix<T, 3, 1>& wi,
             const Eigen::Matrix<T, 3, 1>& wo, const T& cos_i, const T& cos_o) {
  using std::pow;
  using std::sqrt;
  const Eigen::Matrix<T, 3, 1> hsum = wi + wo;
  const T hn = sqrt(hsum.squaredNorm());
  if (!(hn > T(1e-12))) return T(0.0);
  T cos_h = n.dot(hsum) / hn;
  if (!(cos_h > T(0.0))) return T(0.0);
  if (m.brdf == BrdfModel::kBlinnPhong) return (m.shininess + 2.0) / (2.0 * kPi) * pow(cos_h, m.shininess);
  // GGX microfacet (Walter et al. 2007), Smith shadowing, no Fresnel term.
  const double a2 = m.roughness * m.roughness;
  const T t = cos_h * cos_h * (a2 - 1.0) + 1.0;
  const T d = a2 / (kPi * t * t);
  auto g1 = [a2](const T& c) { return 2.0 * c / (c + sqrt(a2 + (1.0 - a2) * c * c)); };
  return d * g1(cos_i) * g1(cos_o) / (4.0 * cos_i * cos_o);
}

// The radiometric weight of one element (triangle u0 u1 u2 with albedo rho) seen from one measurement: the
// integral of the design formula over the element with the integrand at its centroid (`w`), and its
// derivative with respect to the albedo (`w_per_albedo`). False when a cosine is not positive.
template <typename T>
bool ElementWeight(const Eigen::Matrix<T, 3, 1>& u0, const Eigen::Matrix<T, 3, 1>& u1,
                   const Eigen::Matrix<T, 3, 1>& u2, const T& rho, const Material& material,
                   const MeasurementPoint& mp, T* w, T* w_per_albedo) {
  using std::sqrt;
  using V = Eigen::Matrix<T, 3, 1>;
  const V l = mp.l.cast<T>(), s = mp.s.cast<T>(), nl = mp.nl.cast<T>(), ns = mp.ns.cast<T>();
  const V cross = (u1 - u0).cross(u2 - u0);
  const T len = sqrt(cross.squaredNorm());
  if (!(len > T(0.0))) return false;
  const V n = cross / len;
  const V c = (u0 + u1 + u2) / 3.0;
  const V dl = c - l, ds = c - s;
  const T q1 = dl.squaredNorm(), q2 = ds.squaredNorm();
  const T cl = nl.dot(dl), ci = -n.dot(dl), co = -n.dot(ds), cs = ns.dot(ds);
  if (!(cl > T(0.0)) || !(ci > T(0.0)) || !(co > T(0.0)) || !(cs > T(0.0))) return false;
  // cos(l) cos(x_in) cos(x_out) cos(s) / (r1^2 r2^2) = cl ci co cs / (r1^4 r2^4), times the area.
  const T g = 0.5 * len * cl * ci * co * cs / (q1 * q1 * q2 * q2);
  const bool glossy = !(material.brdf == BrdfModel::kLambertian || material.specular == 0.0);
  const double kd = (glossy ? 1.0 - material.specular : 1.0) / kPi;
  *w_per_albedo = g * kd;
  *w = *w_per_albedo * rho;
  if (glossy) {
    const T r1 = sqrt(q1), r2 = sqrt(q2);
    const V wi = -dl / r1, wo = -ds / r2;
    *w += g * material.specular * GlossyLobe<T>(material, n, wi, wo, ci / r1, co / r2);
  }
  return true;
}

// Lambertian ElementWeight with its gradient with respect to the nine element vertex coordinates
// (grad.segment<3>(3k) for vertex k), derived by hand: with N = (u1-u0) x (u2-u0), c the centroid,
// dl = c - l, ds = c - s, a = N.dl, b = N.ds, W = rho/(2 pi) cl cs a b / (|N| |dl|^4 |ds|^4), so
// dW/dc = W (nl/cl + ns/cs + N/a + N/b - 4 dl/|dl|^2 - 4 ds/|ds|^2) and dW/dN = W (dl/a + ds/b - N/|N|^2).
inline bool LambertianWeightGradient(const Eigen::Vector3d& u0, const Eigen::Vector3d& u1,
                                     const Eigen::Vector3d& u2, double rho, const MeasurementPoint& mp,
                                     double* w, double* w_per_albedo, Eigen::Matrix<double, 9, 1>* grad) {
  const Eigen::Vector3d e1 = u1 - u0, e2 = u2 - u0;
  const Eigen::Vector3d N = e1.cross(e2);
  const double L2 = N.squaredNorm();
  if (!(L2 > 0.0)) return false;
  const Eigen::Vector3d c = (u0 + u1 + u2) / 3.0;
  const Eigen::Vector3d dl = c - mp.l, ds = c - mp.s;
  const double q1 = dl.squaredNorm(), q2 = ds.squaredNorm();
  const double cl = mp.nl.dot(dl), cs = mp.ns.dot(ds), a = N.dot(dl), b = N.dot(ds);
  // Cosines at the surface: ci = -a/|N|, co = -b/|N|.
  if (!(cl > 0.0) || !(cs > 0.0) || !(a < 0.0) || !(b < 0.0)) return false;
  const double L = std::sqrt(L2);
  *w_per_albedo = cl * cs * a * b / (2.0 * kPi * L * q1 * q1 * q2 * q2);
  *w = *w_per_albedo * rho;
  const Eigen::Vector3d g_c = *w * (mp.nl / cl + mp.ns / cs + N / a + N / b - 4.0 * dl / q1 - 4.0 * ds / q2);
  const Eigen::Vector3d g_n = *w * (dl / a + ds / b - N / L2);
  // dN = (du1 - du0) x e2 + e1 x (du2 - du0).
  const Eigen::Vector3d g1 = e2.cross(g_n), g2 = g_n.cross(e1);
  grad->segment<3>(0) = g_c / 3.0 - g1 - g2;
  grad->segment<3>(3) = g_c / 3.0 + g1;
  grad->segment<3>(6) = g_c / 3.0 + g2;
  return true;
}

// Gradient of PathInBins with respect to the point.
inline Eigen::Vector3d PathGradient(const Eigen::Vector3d& u, const MeasurementPoint& mp) {
  const Eigen::Vector3d a = u - mp.l, b = u - mp.s;
  return (a / a.norm() + b / b.norm()) * mp.inv_bin_width;
}

// Path length of a point in bins of the measurement's time axis.
template <typename T>
T PathInBins(const Eigen::Matrix<T, 3, 1>& u, const MeasurementPoint& mp) {
  using std::sqrt;
  return (sqrt((u - mp.l.cast<T>()).squaredNorm()) + sqrt((u - mp.s.cast<T>()).squaredNorm())) *
             mp.inv_bin_width +
         mp.bin_offset;
}

// One element seen from one measurement. Calls sink(bin, fraction, weight, weight_per_albedo): `weight` is
// the element's total transport (ElementWeight), `fraction` the part of it in `bin`.
template <typename T, typename Sink>
void ShadeElement(const Eigen::Matrix<T, 3, 1>& u0, const Eigen::Matrix<T, 3, 1>& u1,
                  const Eigen::Matrix<T, 3, 1>& u2, const T& rho, const Material& material,
                  const MeasurementPoint& mp, int bins, Sink&& sink) {
  T w, w_per_albedo;
  if (!ElementWeight<T>(u0, u1, u2, rho, material, mp, &w, &w_per_albedo)) return;
  SplatTriangle<T>(PathInBins<T>(u0, mp), PathInBins<T>(u1, mp), PathInBins<T>(u2, mp), bins,
                   [&](int b, const T& fraction) { sink(b, fraction, w, w_per_albedo); });
}

// Resizes every column of a structure of arrays: vectors and arrays of vectors.
template <typename... Columns>
void ResizeColumns(int count, Columns&... columns) {
  auto resize = [count](auto& column) {
    if constexpr (requires { column.resize(count); }) {
      column.resize(count);
    } else {
      for (auto& a : column) a.resize(count);
    }
  };
  (resize(columns), ...);
}

// Lambertian elements in float structure-of-arrays form.
struct ElementArrays {
  std::vector<float> v[9];  // vertex k coordinate c at v[3k + c]
  std::vector<float> c[3], n[3];
  std::vector<float> w;  // area * albedo / pi
  int size = 0;
  void Resize(int count) {
    size = count;
    ResizeColumns(count, v, c, n, w);
  }
  void Set(int e, const Eigen::Matrix3d& u, double albedo) {
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) v[3 * k + d][e] = static_cast<float>(u(d, k));
    const Eigen::Vector3d cross = (u.col(1) - u.col(0)).cross(u.col(2) - u.col(0));
    const double len = cross.norm();
    const Eigen::Vector3d nn = len > 0 ? Eigen::Vector3d(cross / len) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d cc = u.rowwise().mean();
    for (int d = 0; d < 3; ++d) {
      c[d][e] = static_cast<float>(cc[d]);
      n[d][e] = static_cast<float>(nn[d]);
    }
    w[e] = static_cast<float>(0.5 * len * albedo / kPi);
  }
};

// Float fast path of ShadeElement for Lambertian surfaces, accumulating into h[bins].
void RenderLambertianFast(const ElementArrays& arrays, const MeasurementPoint& mp,
                          const float* laser_visibility, const float* sensor_visibility, int bins, double* h);

}  // namespace umbra::sim

namespace umbra::sim {

// Lambertian elements in double structure-of-arrays form for the hand-written adjoint.
struct AdjointArrays {
  std::vector<double> v[9];    // vertex k coordinate c at v[3k + c]
  std::vector<double> c[3];    // centroid
  std::vector<double> n[3];    // N = (u1 - u0) x (u2 - u0), not normalised
  std::vector<double> k, rho;  // 1 / (2 pi |N|), albedo
  int size = 0;
  void Resize(int count) {
    size = count;
    ResizeColumns(count, v, c, n, k, rho);
  }
  void Set(int e, const Eigen::Matrix3d& u, double albedo) {
    for (int j = 0; j < 3; ++j)
      for (int d = 0; d < 3; ++d) v[3 * j + d][e] = u(d, j);
    const Eigen::Vector3d cross = (u.col(1) - u.col(0)).cross(u.col(2) - u.col(0));
    const Eigen::Vector3d cc = u.rowwise().mean();
    for (int d = 0; d < 3; ++d) {
      c[d][e] = cc[d];
      n[d][e] = cross[d];
    }
    const double len = cross.norm();
    k[e] = len > 0.0 ? 1.0 / (2.0 * kPi * len) : 0.0;
    rho[e] = albedo;
  }
};

// Per-element sums over measurements that LambertianAdjoint accumulates (layout [sum][element of the chunk]),
// with coef = visibility * sum_b g_b F_b and cw = coef * W (see LambertianWeightGradient for the symbols):
//   0-2: sum cw (nl/cl + ns/cs - 4 dl/q1 - 4 ds/q2)   3: sum cw (1/a + 1/b)
//   4-6: sum cw (dl/a + ds/b)                           7: sum cw
//   8-16: vertex k: sum visibility W dF/dp_k grad p_k  17: sum coef W/rho
// so that dW/dc = [0-2] + N [3], dW/dN = [4-6] - N/|N|^2 [7] (LambertianAdjointToVertices).
constexpr int kAdjointSums = 18;
// Rows of g are padded: g[m * AdjointRowStride(bins) + kAdjointPad + bin], zero outside [0, bins).
constexpr int kAdjointPad = 2;
constexpr int kAdjointBins = 8;  // elements covering at most this many bins take the fast adjoint
inline int AdjointRowStride(int bins) { return bins + kAdjointPad + kAdjointBins + 1; }

// The adjoint of the Lambertian kernel for elements [begin, begin + count) over all
// measurements: adds into acc[kAdjointSums][count] (zeroed by the caller). (element, measurement) pairs whose
// path range is wider than kAdjointBins bins are appended to `fallback` for the generic kernel. Visibility
// tables are [point][element] with `ne` elements per point, or null.
void LambertianAdjoint(const AdjointArrays& elements, int begin, int count, const MeasurementPoint* points,
                       int measurements, const double* g, int bins, const float* laser_visibility,
                       const float* sensor_visibility, int ne, double* acc,
                       std::vector<std::pair<int, int>>* fallback);

// The element gradient (nine vertex coordinates) and albedo derivative from the sums above.
inline void LambertianAdjointToVertices(const Eigen::Matrix3d& u, const double* s,
                                        Eigen::Matrix<double, 9, 1>* grad, double* d_albedo) {
  const Eigen::Vector3d e1 = u.col(1) - u.col(0), e2 = u.col(2) - u.col(0);
  const Eigen::Vector3d N = e1.cross(e2);
  const double L2 = N.squaredNorm();
  const Eigen::Vector3d g_c = Eigen::Vector3d(s[0], s[1], s[2]) + N * s[3];
  const Eigen::Vector3d g_n = Eigen::Vector3d(s[4], s[5], s[6]) - N * (L2 > 0.0 ? s[7] / L2 : 0.0);
  const Eigen::Vector3d g1 = e2.cross(g_n), g2 = g_n.cross(e1);
  grad->segment<3>(0) = g_c / 3.0 - g1 - g2 + Eigen::Vector3d(s[8], s[9], s[10]);
  grad->segment<3>(3) = g_c / 3.0 + g1 + Eigen::Vector3d(s[11], s[12], s[13]);
  grad->segment<3>(6) = g_c / 3.0 + g2 + Eigen::Vector3d(s[14], s[15], s[16]);
  *d_albedo = s[17];
}

}  // namespace umbra::sim
