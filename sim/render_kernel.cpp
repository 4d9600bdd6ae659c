#include "sim/render_kernel.h"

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

// Padding of the accumulation buffer: the fast path writes bins b0 .. b0 + 3 for b0 in [-kPad, bins].
constexpr int kPad = 2;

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
  alignas(64) float W[kChunk], P0[kChunk], P1[kChunk], P2[kChunk], M0[kChunk], M1[kChunk], M2[kChunk],
      M3[kChunk];
  alignas(64) int B0[kChunk], Slow[kChunk];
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
      P0[i] = p0;
      P1[i] = p1;
      P2[i] = p2;
    }
    for (int i = 0; i < count; ++i) {
      if (!(W[i] > 0.0f)) continue;
      if (!Slow[i]) {
        double* t = h + B0[i];
        t[0] += M0[i];
        t[1] += M1[i];
        t[2] += M2[i];
        t[3] += M3[i];
      } else {
        SplatFloat(W[i], P0[i], P1[i], P2[i], bins, h);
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
  std::vector<double> padded(bins + 2 * kPad + 2, 0.0);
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

}  // namespace umbra::sim
