#include "sim/rng.h"

#include <cmath>

namespace umbra::sim {

ExponentialZiggurat::ExponentialZiggurat() {
  const double m2 = 4294967296.0, v = 3.949659822581572e-3;
  double de = kR, te = kR;
  const double q = v / std::exp(-de);
  k[0] = static_cast<std::uint32_t>((de / q) * m2);
  k[1] = 0;
  w[0] = q / m2;
  w[255] = de / m2;
  f[0] = 1.0;
  f[255] = std::exp(-de);
  for (int i = 254; i >= 1; --i) {
    de = -std::log(v / de + std::exp(-de));
    k[i + 1] = static_cast<std::uint32_t>((de / te) * m2);
    te = de;
    f[i] = std::exp(-de);
    w[i] = de / m2;
  }
}

const ExponentialZiggurat& ExponentialZiggurat::Get() {
  static const ExponentialZiggurat z;
  return z;
}

Rng::Rng(std::uint64_t seed, std::uint64_t stream) : zig_(&ExponentialZiggurat::Get()) {
  std::uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull);
  for (auto& s : s_) s = SplitMix64(x);
}

double Rng::Exponential(double mean) { return -mean * std::log1p(-Uniform()); }

double Rng::ExponentialOutsideCore(std::uint32_t j, int i) {
  const ExponentialZiggurat& z = *zig_;
  while (true) {
    if (i == 0) return ExponentialZiggurat::kR - std::log1p(-Uniform());  // the tail beyond R
    const double x = j * z.w[i];
    if (z.f[i] + Uniform() * (z.f[i - 1] - z.f[i]) < std::exp(-x)) return x;
    const std::uint64_t r = (*this)();
    j = static_cast<std::uint32_t>(r >> 32);
    i = static_cast<int>(r & 255u);
    if (j < z.k[i]) return j * z.w[i];
  }
}

}  // namespace umbra::sim
