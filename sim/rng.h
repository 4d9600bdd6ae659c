// The simulator's random numbers: xoshiro256++ (Blackman & Vigna 2019) with an inline ziggurat exponential
// (Marsaglia & Tsang 2000), fast enough for the photon-by-photon sampler of the simulated time tagger.
#pragma once

#include <cstdint>

namespace umbra::sim {

// SplitMix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number generators", OOPSLA): advances
// `state` by the golden-ratio increment and returns it mixed. Seeds Rng and decorrelates stream seeds.
inline std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Ziggurat tables of the standard exponential distribution, 256 layers (Marsaglia & Tsang 2000, "The
// ziggurat method for generating random variables", J. Stat. Softw. 5(8)).
struct ExponentialZiggurat {
  static constexpr double kR = 7.697117470131487;  // start of the tail
  std::uint32_t k[256];                            // acceptance bounds of the 32-bit draw per layer
  double w[256];                                   // 32-bit draw -> x scale per layer
  double f[256];                                   // exp(-x) at the layer boundaries
  static const ExponentialZiggurat& Get();

 private:
  ExponentialZiggurat();
};

// A fast, seedable generator satisfying UniformRandomBitGenerator. Copy it into a local variable in hot
// loops: the compiler then keeps the state in registers.
class Rng {
 public:
  using result_type = std::uint64_t;
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0);
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() {
    const std::uint64_t result = Rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  double Uniform() { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Exponential(double mean);
  // A standard exponential variate by the ziggurat method: one draw and one comparison 99 % of the time.
  double StandardExponential() {
    const std::uint64_t r = (*this)();
    const auto j = static_cast<std::uint32_t>(r >> 32);
    const int i = static_cast<int>(r & 255u);
    if (j < zig_->k[i]) [[likely]]
      return j * zig_->w[i];
    return ExponentialOutsideCore(j, i);
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  // The rest of the ziggurat step for a draw (j, i) outside layer i's rectangle core: tail or wedge test,
  // new draws until one is accepted.
  double ExponentialOutsideCore(std::uint32_t j, int i);
  std::uint64_t s_[4];
  const ExponentialZiggurat* zig_;
};

}  // namespace umbra::sim
