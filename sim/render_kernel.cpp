#include "sim/internal/render_kernel.h"

namespace umbra::sim {
namespace {

constexpr int kChunk = 256;

// Float version of SplatTriangle for one element.
[[gnu::always_inline]] inline void SplatFloat(float w, float a, float b, float c, int bins, double* h) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  if (!(c >= 0.0f) || !(a < static_cast<float>(bins))) return;
  const int b0 = a < 0.0f ? -1 : static_cast<int>(a);
  const int b2 = c >= static_cast<float>(bins) ? bins : static_cast<int>(c);
  if (b0 == b2) {
    h[b0] += w;
    return;
  }
  const float span = c - a, d1 = b - a, d2 = c - b;
  const float k1 = d1 > 0.0f ? 1.0f / (span * d1) : 0.0f;
  const float k2 = d2 > 0.0f ? 1.0f / (span * d2) : 0.0f;
  auto cdf = [&](float x) { return x <= b ? (x - a) * (x - a) * k1 : 1.0f - (c - x) * (c - x) * k2; };
  const int lo = std::max(b0, 0), hi = std::min(b2, bins - 1);
  float prev = b0 < 0 ? cdf(0.0f) : 0.0f;
  for (int bin = lo; bin <= hi; ++bin) {
    const float next = bin == b2 ? 1.0f : cdf(static_cast<float>(bin + 1));
    h[bin] += w * (next - prev);
    prev = next;
  }
}

// Padding of the accumulation buffer: the fast paths write bins b0 .. b0 + kWide - 1 for b0 in [-kPad, bins].
constexpr int kPad = 2;
// Second fast path: elements whose path range covers 5 to kWide bins (coarse elements, fine bins).
constexpr int kWide = 8;

template <bool kConfocal, bool kVisibility>
[[gnu::always_inline]] inline void Render(const ElementArrays& E, const MeasurementPoint& mp, const float* vl,
                                          const float* vs, int bins, double* hp) {
  const float lx = mp.l.x(), ly = mp.l.y(), lz = mp.l.z();
  const float sx = mp.s.x(), sy = mp.s.y(), sz = mp.s.z();
  const float nlx = mp.nl.x(), nly = mp.nl.y(), nlz = mp.nl.z();
  const float nsx = mp.ns.x(), nsy = mp.ns.y(), nsz = mp.ns.z();
  const float ib = static_cast<float>(mp.inv_bin_width), off = static_cast<float>(mp.bin_offset);
  const float fbins = static_cast<float>(bins);
  // Per element: the first bin touched and the masses of it and the next three (common case: the path range
  // covers at most four bins), or a flag for the general loop.
  alignas(64) float W[kChunk], A[kChunk], B[kChunk], C[kChunk], M0[kChunk], M1[kChunk], M2[kChunk],
      M3[kChunk];
  alignas(64) int B0[kChunk], Slow[kChunk];
  // Wide elements (index into the chunk), their first bin and the masses of kWide bins.
  alignas(64) float WM[kWide][kChunk];
  alignas(64) int Wide[kChunk], WB[kChunk], WSlow[kChunk];
  const float *v0x = E.v[0].data(), *v0y = E.v[1].data(), *v0z = E.v[2].data();
  const float *v1x = E.v[3].data(), *v1y = E.v[4].data(), *v1z = E.v[5].data();
  const float *v2x = E.v[6].data(), *v2y = E.v[7].data(), *v2z = E.v[8].data();
  const float *cx = E.c[0].data(), *cy = E.c[1].data(), *cz = E.c[2].data();
  const float *nx = E.n[0].data(), *ny = E.n[1].data(), *nz = E.n[2].data();
  const float* ew = E.w.data();
  double* h = hp + kPad;
  for (int start = 0; start < E.size; start += kChunk) {
    const int count = std::min(kChunk, E.size - start);
#pragma omp simd
    for (int i = 0; i < count; ++i) {
      const int e = start + i;
      const float dlx = cx[e] - lx, dly = cy[e] - ly, dlz = cz[e] - lz;
      const float q1 = dlx * dlx + dly * dly + dlz * dlz;
      const float cl = nlx * dlx + nly * dly + nlz * dlz;
      const float ci = -(nx[e] * dlx + ny[e] * dly + nz[e] * dlz);
      float w, p0, p1, p2;
      if constexpr (kConfocal) {
        const float cs = nsx * dlx + nsy * dly + nsz * dlz;
        w = ew[e] * std::max(cl, 0.0f) * std::max(ci, 0.0f) * std::max(ci, 0.0f) * std::max(cs, 0.0f) /
            (q1 * q1 * q1 * q1);
        auto p = [&](float x, float y, float z) {
          return 2.0f * std::sqrt((x - lx) * (x - lx) + (y - ly) * (y - ly) + (z - lz) * (z - lz)) * ib + off;
        };
        p0 = p(v0x[e], v0y[e], v0z[e]);
        p1 = p(v1x[e], v1y[e], v1z[e]);
        p2 = p(v2x[e], v2y[e], v2z[e]);
      } else {
        const float dsx = cx[e] - sx, dsy = cy[e] - sy, dsz = cz[e] - sz;
        const float q2 = dsx * dsx + dsy * dsy + dsz * dsz;
        const float co = -(nx[e] * dsx + ny[e] * dsy + nz[e] * dsz);
        const float cs = nsx * dsx + nsy * dsy + nsz * dsz;
        w = ew[e] * std::max(cl, 0.0f) * std::max(ci, 0.0f) * std::max(co, 0.0f) * std::max(cs, 0.0f) /
            (q1 * q1 * q2 * q2);
        auto p = [&](float x, float y, float z) {
          return (std::sqrt((x - lx) * (x - lx) + (y - ly) * (y - ly) + (z - lz) * (z - lz)) +
                  std::sqrt((x - sx) * (x - sx) + (y - sy) * (y - sy) + (z - sz) * (z - sz))) *
                     ib +
                 off;
        };
        p0 = p(v0x[e], v0y[e], v0z[e]);
        p1 = p(v1x[e], v1y[e], v1z[e]);
        p2 = p(v2x[e], v2y[e], v2z[e]);
      }
      if constexpr (kVisibility) w *= vl[e] * vs[e];
      // Sorted path values a <= b <= c (in bins) and the piecewise-quadratic CDF at the next two edges.
      const float lo = std::min(p0, p1), hi = std::max(p0, p1);
      const float a = std::min(lo, p2), c = std::max(hi, p2), b = std::max(lo, std::min(hi, p2));
      const float fa = std::floor(std::max(a, -4.0f));
      const float span = c - a, d1 = b - a, d2 = c - b;
      const float k1 = d1 > 0.0f ? 1.0f / (span * d1) : 0.0f;
      const float k2 = d2 > 0.0f ? 1.0f / (span * d2) : 0.0f;
      auto cdf = [&](float x) {
        const float r = x <= b ? (x - a) * (x - a) * k1 : 1.0f - (c - x) * (c - x) * k2;
        return x >= c ? 1.0f : r;
      };
      const float f1 = cdf(fa + 1.0f), f2 = cdf(fa + 2.0f), f3 = cdf(fa + 3.0f);
      const bool outside = !(c >= 0.0f) || !(a < fbins) || !(w > 0.0f);
      W[i] = outside ? 0.0f : w;
      M0[i] = w * f1;
      M1[i] = w * (f2 - f1);
      M2[i] = w * (f3 - f2);
      M3[i] = w * (1.0f - f3);
      B0[i] = static_cast<int>(fa);
      Slow[i] = (c > fa + 4.0f) | (a < -static_cast<float>(kPad)) | (fa > fbins);
      A[i] = a;
      B[i] = b;
      C[i] = c;
    }
    int nw = 0;
    for (int i = 0; i < count; ++i) {
      if (!(W[i] > 0.0f)) continue;
      if (!Slow[i]) {
        double* t = h + B0[i];
        t[0] += M0[i];
        t[1] += M1[i];
        t[2] += M2[i];
        t[3] += M3[i];
      } else {
        Wide[nw++] = i;
      }
    }
    // Wide elements: the same CDF differences at kWide - 1 edges, vectorised across elements.
#pragma omp simd
    for (int j = 0; j < nw; ++j) {
      const int i = Wide[j];
      const float a = A[i], b = B[i], c = C[i], w = W[i];
      const float fa = std::floor(std::max(a, -4.0f));
      const float span = c - a, d1 = b - a, d2 = c - b;
      const float k1 = d1 > 0.0f ? 1.0f / (span * d1) : 0.0f;
      const float k2 = d2 > 0.0f ? 1.0f / (span * d2) : 0.0f;
      float prev = 0.0f;
      for (int q = 0; q < kWide; ++q) {
        const float x = fa + static_cast<float>(q + 1);
        const float r = x <= b ? (x - a) * (x - a) * k1 : 1.0f - (c - x) * (c - x) * k2;
        const float next = q == kWide - 1 || x >= c ? 1.0f : r;
        WM[q][j] = w * (next - prev);
        prev = next;
      }
      WB[j] = static_cast<int>(fa);
      WSlow[j] = (c > fa + static_cast<float>(kWide)) | (a < -static_cast<float>(kPad)) | (fa > fbins);
    }
    for (int j = 0; j < nw; ++j) {
      if (!WSlow[j]) {
        double* t = h + WB[j];
        for (int q = 0; q < kWide; ++q) t[q] += WM[q][j];
      } else {
        const int i = Wide[j];
        SplatFloat(W[i], A[i], B[i], C[i], bins, h);
      }
    }
  }
}

// One copy per instruction set (AVX-512, AVX2, baseline), chosen at load time.
[[gnu::target_clones("avx512f", "avx2", "default")]] void RenderConfocal(const ElementArrays& a,
                                                                         const MeasurementPoint& mp, int bins,
                                                                         double* h) {
  Render<true, false>(a, mp, nullptr, nullptr, bins, h);
}
[[gnu::target_clones("avx512f", "avx2", "default")]] void RenderConfocalVisible(const ElementArrays& a,
                                                                                const MeasurementPoint& mp,
                                                                                const float* vl,
                                                                                const float* vs, int bins,
                                                                                double* h) {
  Render<true, true>(a, mp, vl, vs, bins, h);
}
[[gnu::target_clones("avx512f", "avx2", "default")]] void RenderPair(const ElementArrays& a,
                                                                     const MeasurementPoint& mp, int bins,
                                                                     double* h) {
  Render<false, false>(a, mp, nullptr, nullptr, bins, h);
}
[[gnu::target_clones("avx512f", "avx2", "default")]] void RenderPairVisible(const ElementArrays& a,
                                                                            const MeasurementPoint& mp,
                                                                            const float* vl, const float* vs,
                                                                            int bins, double* h) {
  Render<false, true>(a, mp, vl, vs, bins, h);
}

}  // namespace

void RenderLambertianFast(const ElementArrays& arrays, const MeasurementPoint& mp,
                          const float* laser_visibility, const float* sensor_visibility, int bins,
                          double* h_out) {
  const bool vis = laser_visibility && sensor_visibility;
  std::vector<double> padded(bins + kPad + kWide + 1, 0.0);
  double* h = padded.data();
  if (mp.confocal) {
    if (vis)
      RenderConfocalVisible(arrays, mp, laser_visibility, sensor_visibility, bins, h);
    else
      RenderConfocal(arrays, mp, bins, h);
  } else {
    if (vis)
      RenderPairVisible(arrays, mp, laser_visibility, sensor_visibility, bins, h);
    else
      RenderPair(arrays, mp, bins, h);
  }
  for (int b = 0; b < bins; ++b) h_out[b] += padded[b + kPad];
}

namespace {

constexpr int kAdjointChunk = 64;

// Bins of the adjoint's first pass: most elements cover at most this many (kAdjointBins for the rest).
constexpr int kNarrowBins = 4;

// One measurement of LambertianAdjoint: the forward quantities of ShadeElement in double, then the reverse
// pass by hand. Bin fractions are CDF differences F_q = C(x_{q+1}) - C(x_q) at edges x_q = fa + q, so
// sum_q g_q F_q = g_{K-1} + sum_{q=1}^{K-1} C(x_q) (g_{q-1} - g_q), differentiated in the sorted path values,
// over K = kBins bins from fa (edges at or beyond the last path value have C = 1 and telescope, so any K
// that covers the element gives the same sums up to rounding). Loop index j is chunk element index[j]
// when kIndexed (the second pass over the elements the first found wider than kNarrowBins), else j. Sets
// wide[j] for valid pairs that cover more than kBins bins (or start before the padding); those add nothing.
template <bool kConfocal, bool kVisibility, int kBins, bool kIndexed>
[[gnu::always_inline]] inline void AdjointMeasurement(const AdjointArrays& E, int begin, const int* index,
                                                      int count, const MeasurementPoint& mp, const double* gm,
                                                      int bins, const float* vl, const float* vs, double* acc,
                                                      int* wide_out) {
  const double lx = mp.l.x(), ly = mp.l.y(), lz = mp.l.z();
  const double sx = mp.s.x(), sy = mp.s.y(), sz = mp.s.z();
  const double nlx = mp.nl.x(), nly = mp.nl.y(), nlz = mp.nl.z();
  const double nsx = mp.ns.x(), nsy = mp.ns.y(), nsz = mp.ns.z();
  const double ib = mp.inv_bin_width, off = mp.bin_offset;
  const double fbins = static_cast<double>(bins);
  const double* g = gm + kAdjointPad;
  const double *v0x = E.v[0].data() + begin, *v0y = E.v[1].data() + begin, *v0z = E.v[2].data() + begin;
  const double *v1x = E.v[3].data() + begin, *v1y = E.v[4].data() + begin, *v1z = E.v[5].data() + begin;
  const double *v2x = E.v[6].data() + begin, *v2y = E.v[7].data() + begin, *v2z = E.v[8].data() + begin;
  const double *cx = E.c[0].data() + begin, *cy = E.c[1].data() + begin, *cz = E.c[2].data() + begin;
  const double *nx = E.n[0].data() + begin, *ny = E.n[1].data() + begin, *nz = E.n[2].data() + begin;
  const double *ek = E.k.data() + begin, *er = E.rho.data() + begin;
  struct Leg {
    double p, ux, uy, uz;  // path length in bins and its gradient direction (sum of the two unit legs)
  };
  auto leg = [&](double x, double y, double z) {
    const double ax = x - lx, ay = y - ly, az = z - lz;
    const double ra = std::sqrt(ax * ax + ay * ay + az * az);
    if constexpr (kConfocal) {
      const double ir = 2.0 / ra;
      return Leg{2.0 * ra * ib + off, ax * ir, ay * ir, az * ir};
    } else {
      const double bx = x - sx, by = y - sy, bz = z - sz;
      const double rb = std::sqrt(bx * bx + by * by + bz * bz);
      const double ir = 1.0 / (ra * rb);
      return Leg{(ra + rb) * ib + off, (ax * rb + bx * ra) * ir, (ay * rb + by * ra) * ir,
                 (az * rb + bz * ra) * ir};
    }
  };
#pragma omp simd simdlen(8)
  for (int j = 0; j < count; ++j) {
    int i = j;
    if constexpr (kIndexed) i = index[j];
    const double dlx = cx[i] - lx, dly = cy[i] - ly, dlz = cz[i] - lz;
    const double q1 = dlx * dlx + dly * dly + dlz * dlz;
    const double cl = nlx * dlx + nly * dly + nlz * dlz;
    const double a = nx[i] * dlx + ny[i] * dly + nz[i] * dlz;
    double dsx, dsy, dsz, q2, cs, b;
    if constexpr (kConfocal) {
      dsx = dlx, dsy = dly, dsz = dlz, q2 = q1, b = a;
      cs = nsx * dlx + nsy * dly + nsz * dlz;
    } else {
      dsx = cx[i] - sx, dsy = cy[i] - sy, dsz = cz[i] - sz;
      q2 = dsx * dsx + dsy * dsy + dsz * dsz;
      cs = nsx * dsx + nsy * dsy + nsz * dsz;
      b = nx[i] * dsx + ny[i] * dsy + nz[i] * dsz;
    }
    double vis = 1.0;
    if constexpr (kVisibility) vis = static_cast<double>(vl[begin + i]) * static_cast<double>(vs[begin + i]);
    // 64-bit masks (not bool) keep the vectorisation factor at the double width.
    const long valid = long{cl > 0.0} & long{cs > 0.0} & long{a < 0.0} & long{b < 0.0} & long{vis > 0.0};
    // Reciprocals from two divisions.
    const double r4 = 1.0 / (cl * cs * a * b), rq = 1.0 / (q1 * q2);
    const double icl = r4 * cs * a * b, ics = r4 * cl * a * b, ia = r4 * cl * cs * b, ibb = r4 * cl * cs * a;
    const double iq1 = rq * q2, iq2 = rq * q1;
    const double wpa = ek[i] * cl * cs * a * b * rq * rq;
    const double w = wpa * er[i];
    const Leg L0 = leg(v0x[i], v0y[i], v0z[i]), L1 = leg(v1x[i], v1y[i], v1z[i]),
              L2 = leg(v2x[i], v2y[i], v2z[i]);
    // Sort as SplatTriangle does (same comparisons), keeping which vertex is which.
    double s0 = L0.p, s1 = L1.p, s2 = L2.p, i0 = 0.0, i1 = 1.0, i2 = 2.0;
    {
      const bool c = s0 > s1;
      const double t = s0, ti = i0;
      s0 = c ? s1 : s0, s1 = c ? t : s1, i0 = c ? i1 : i0, i1 = c ? ti : i1;
    }
    {
      const bool c = s1 > s2;
      const double t = s1, ti = i1;
      s1 = c ? s2 : s1, s2 = c ? t : s2, i1 = c ? i2 : i1, i2 = c ? ti : i2;
    }
    {
      const bool c = s0 > s1;
      const double t = s0, ti = i0;
      s0 = c ? s1 : s0, s1 = c ? t : s1, i0 = c ? i1 : i0, i1 = c ? ti : i1;
    }
    const double fa = std::floor(std::max(s0, -4.0));
    const long wide = long{s2 > fa + kBins} | long{s0 < -double(kAdjointPad)} | long{fa > fbins};
    const double span = s2 - s0, d1 = s1 - s0, d2 = s2 - s1;
    const double k1 = d1 > 0.0 ? 1.0 / (span * d1) : 0.0;
    const double k2 = d2 > 0.0 ? 1.0 / (span * d2) : 0.0;
    const int b0 = static_cast<int>(std::min(std::max(fa, -double(kAdjointPad)), fbins));
    double gq[kBins];
#pragma GCC unroll 8
    for (int q = 0; q < kBins; ++q) gq[q] = g[b0 + q];
    double S = gq[kBins - 1], dA = 0.0, dB = 0.0, dC = 0.0;
#pragma GCC unroll 8
    for (int q = 1; q < kBins; ++q) {
      const double x = fa + q;
      const double dg = gq[q - 1] - gq[q];
      const double tr = x - s0, Cr = tr * tr * k1;
      const double tf = s2 - x, G = tf * tf * k2;
      const bool rising = x <= s1, beyond = x >= s2;
      const double C = beyond ? 1.0 : rising ? Cr : 1.0 - G;
      const double ca = beyond ? 0.0 : rising ? -2.0 * tr * k1 + Cr * k1 * (span + d1) : -G * k2 * d2;
      const double cb = beyond ? 0.0 : rising ? -Cr * k1 * span : -G * k2 * span;
      const double cc = beyond ? 0.0 : rising ? -Cr * k1 * d1 : G * k2 * (d2 + span) - 2.0 * tf * k2;
      S += C * dg;
      dA += ca * dg;
      dB += cb * dg;
      dC += cc * dg;
    }
    const bool ok = (valid & ~wide) != 0;
    const double coef = vis * S, cw = coef * w, pw = vis * w * ib;
    double* A = acc + i;
    A[0 * kAdjointChunk] += ok ? cw * (nlx * icl + nsx * ics - 4.0 * (dlx * iq1 + dsx * iq2)) : 0.0;
    A[1 * kAdjointChunk] += ok ? cw * (nly * icl + nsy * ics - 4.0 * (dly * iq1 + dsy * iq2)) : 0.0;
    A[2 * kAdjointChunk] += ok ? cw * (nlz * icl + nsz * ics - 4.0 * (dlz * iq1 + dsz * iq2)) : 0.0;
    A[3 * kAdjointChunk] += ok ? cw * (ia + ibb) : 0.0;
    A[4 * kAdjointChunk] += ok ? cw * (dlx * ia + dsx * ibb) : 0.0;
    A[5 * kAdjointChunk] += ok ? cw * (dly * ia + dsy * ibb) : 0.0;
    A[6 * kAdjointChunk] += ok ? cw * (dlz * ia + dsz * ibb) : 0.0;
    A[7 * kAdjointChunk] += ok ? cw : 0.0;
    A[17 * kAdjointChunk] += ok ? coef * wpa : 0.0;
    // d(sum)/d(vertex path): dA for the vertex sorted first, dB second, dC third.
    const double dp0 = pw * (i0 == 0.0 ? dA : i1 == 0.0 ? dB : dC);
    const double dp1 = pw * (i0 == 1.0 ? dA : i1 == 1.0 ? dB : dC);
    const double dp2 = pw * (i0 == 2.0 ? dA : i1 == 2.0 ? dB : dC);
    A[8 * kAdjointChunk] += ok ? dp0 * L0.ux : 0.0;
    A[9 * kAdjointChunk] += ok ? dp0 * L0.uy : 0.0;
    A[10 * kAdjointChunk] += ok ? dp0 * L0.uz : 0.0;
    A[11 * kAdjointChunk] += ok ? dp1 * L1.ux : 0.0;
    A[12 * kAdjointChunk] += ok ? dp1 * L1.uy : 0.0;
    A[13 * kAdjointChunk] += ok ? dp1 * L1.uz : 0.0;
    A[14 * kAdjointChunk] += ok ? dp2 * L2.ux : 0.0;
    A[15 * kAdjointChunk] += ok ? dp2 * L2.uy : 0.0;
    A[16 * kAdjointChunk] += ok ? dp2 * L2.uz : 0.0;
    wide_out[j] = static_cast<int>(valid & wide);
  }
}

// AdjointMeasurement for the measurement's kind (confocal or not, with visibility or not).
template <int kBins, bool kIndexed>
[[gnu::always_inline]] inline void AdjointPass(const AdjointArrays& E, int begin, const int* index, int count,
                                               const MeasurementPoint& mp, const double* gm, int bins,
                                               const float* vl, const float* vs, double* acc, int* wide_out) {
  if (mp.confocal && vl)
    AdjointMeasurement<true, true, kBins, kIndexed>(E, begin, index, count, mp, gm, bins, vl, vs, acc,
                                                    wide_out);
  else if (mp.confocal)
    AdjointMeasurement<true, false, kBins, kIndexed>(E, begin, index, count, mp, gm, bins, vl, vs, acc,
                                                     wide_out);
  else if (vl)
    AdjointMeasurement<false, true, kBins, kIndexed>(E, begin, index, count, mp, gm, bins, vl, vs, acc,
                                                     wide_out);
  else
    AdjointMeasurement<false, false, kBins, kIndexed>(E, begin, index, count, mp, gm, bins, vl, vs, acc,
                                                      wide_out);
}

}  // namespace
namespace {

[[gnu::target_clones("avx512f", "avx2", "default")]] void AdjointChunk(
    const AdjointArrays& elements, int begin, int count, const MeasurementPoint* points, int measurements,
    const double* g, int bins, const float* laser_visibility, const float* sensor_visibility, int ne,
    double* acc, std::vector<std::pair<int, int>>* fallback) {
  const int stride = AdjointRowStride(bins);
  alignas(64) int wider[kAdjointChunk], slow[kAdjointChunk], list[kAdjointChunk];
  for (int m = 0; m < measurements; ++m) {
    const MeasurementPoint& mp = points[m];
    const double* gm = g + static_cast<size_t>(m) * stride;
    const float* vl = laser_visibility ? laser_visibility + static_cast<size_t>(mp.laser) * ne : nullptr;
    const float* vs = sensor_visibility ? sensor_visibility + static_cast<size_t>(mp.sensor) * ne : nullptr;
    // Every element over kNarrowBins, then the ones wider than that over kAdjointBins.
    AdjointPass<kNarrowBins, false>(elements, begin, list, count, mp, gm, bins, vl, vs, acc, wider);
    int n = 0;
    for (int i = 0; i < count; ++i)
      if (wider[i]) list[n++] = i;
    if (n == 0) continue;
    AdjointPass<kAdjointBins, true>(elements, begin, list, n, mp, gm, bins, vl, vs, acc, slow);
    for (int j = 0; j < n; ++j)
      if (slow[j]) fallback->emplace_back(begin + list[j], m);
  }
}

}  // namespace

void LambertianAdjoint(const AdjointArrays& elements, int begin, int count, const MeasurementPoint* points,
                       int measurements, const double* g, int bins, const float* laser_visibility,
                       const float* sensor_visibility, int ne, double* acc,
                       std::vector<std::pair<int, int>>* fallback) {
  for (int start = 0; start < count; start += kAdjointChunk) {
    const int n = std::min(kAdjointChunk, count - start);
    // The chunk kernel works on rows of kAdjointChunk (a fixed stride keeps its stores independent).
    alignas(64) double block[kAdjointSums * kAdjointChunk] = {};
    AdjointChunk(elements, begin + start, n, points, measurements, g, bins, laser_visibility,
                 sensor_visibility, ne, block, fallback);
    for (int j = 0; j < kAdjointSums; ++j)
      for (int i = 0; i < n; ++i) acc[j * count + start + i] += block[j * kAdjointChunk + i];
  }
}

}  // namespace umbra::sim
