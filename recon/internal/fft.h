// FFTW3 (single precision) for the reconstruction methods: aligned buffers and plans that are created
// once per size and reused. FFTW's planner is not thread-safe, so every plan creation and destruction goes
// through one mutex; executing plans (the new-array interface) is thread-safe.
#pragma once

#include <fftw3.h>

#include <complex>
#include <cstddef>
#include <memory>
#include <vector>

namespace umbra::recon {

using cfloat = std::complex<float>;

// fftwf_malloc'ed storage (SIMD-aligned, as the plans assume).
template <typename T>
class FftwBuffer {
 public:
  FftwBuffer() = default;
  explicit FftwBuffer(size_t n) : n_(n), data_(static_cast<T*>(fftwf_malloc(sizeof(T) * (n ? n : 1)))) {}
  ~FftwBuffer() { fftwf_free(data_); }
  FftwBuffer(FftwBuffer&& o) noexcept : n_(o.n_), data_(o.data_) { o.n_ = 0, o.data_ = nullptr; }
  FftwBuffer& operator=(FftwBuffer&& o) noexcept {
    std::swap(n_, o.n_);
    std::swap(data_, o.data_);
    return *this;
  }
  FftwBuffer(const FftwBuffer&) = delete;
  FftwBuffer& operator=(const FftwBuffer&) = delete;

  T* data() { return data_; }
  const T* data() const { return data_; }
  size_t size() const { return n_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  void Zero();

 private:
  size_t n_ = 0;
  T* data_ = nullptr;
};

// One FFTW plan (owned; destroyed under the planner lock).
class FftPlan {
 public:
  enum class Kind { kR2C, kC2R, kC2CForward, kC2CBackward };
  // A plan for a row-major array of `dims` (the real-side shape for r2c / c2r), `howmany` transforms laid
  // out one after the other, using `threads` threads. FFTW_ESTIMATE: planning takes microseconds.
  // `in_place`: executed with in == out (c2c only; FFTW requires the same in-place-ness as planned).
  // Null when FFTW cannot plan it.
  static std::unique_ptr<FftPlan> Make(Kind kind, std::vector<int> dims, int threads, int howmany = 1,
                                       bool in_place = false);
  ~FftPlan();
  FftPlan(const FftPlan&) = delete;
  FftPlan& operator=(const FftPlan&) = delete;

  Kind kind() const { return kind_; }
  const std::vector<int>& dims() const { return dims_; }
  int threads() const { return threads_; }
  // Executes on buffers (allocated with FftwBuffer, same alignment as at planning). In-place allowed.
  void Execute(float* in, cfloat* out) const;   // r2c
  void Execute(cfloat* in, float* out) const;   // c2r (destroys `in`)
  void Execute(cfloat* in, cfloat* out) const;  // c2c (in == out exactly when planned in place)

  // Number of complex values of the r2c output of real shape `dims` (last dimension n/2 + 1).
  static size_t ComplexSize(const std::vector<int>& dims);
  static size_t RealSize(const std::vector<int>& dims);

 private:
  FftPlan(Kind kind, std::vector<int> dims, int threads)
      : kind_(kind), dims_(std::move(dims)), threads_(threads) {}
  Kind kind_;
  std::vector<int> dims_;
  int threads_;
  fftwf_plan plan_ = nullptr;
};

// The 3-D real FFT of a zero-padded array, pruned (the separable transform skips the lines that are all
// zero on the way in and the lines nobody reads on the way out). The real array is [2 nx][2 ny][2 m]
// (row-major) and is nonzero only in its low [nx][ny][m] corner; the spectrum is the r2c layout
// [2 nx][2 ny][m + 1], exactly what a full r2c transform gives. Forward: r2c along z for the nx * ny
// nonzero columns, c2c along y for the nx nonzero planes, c2c along x everywhere (3/4 and 1/2 of the first
// two passes skipped). Inverse (unnormalised, like FFTW): the same passes backwards, c2r only for the
// nx * ny columns of the low corner; the rest of the real array is left as it was.
class PaddedFft3 {
 public:
  static std::unique_ptr<PaddedFft3> Make(int nx, int ny, int m, int threads);
  ~PaddedFft3();
  PaddedFft3(const PaddedFft3&) = delete;
  PaddedFft3& operator=(const PaddedFft3&) = delete;

  size_t real_size() const { return static_cast<size_t>(4) * nx_ * ny_ * 2 * m_; }
  size_t complex_size() const { return static_cast<size_t>(4) * nx_ * ny_ * (m_ + 1); }
  // `real` must be zero outside the low corner; `spectrum` is overwritten entirely.
  void Forward(float* real, cfloat* spectrum) const;
  // Destroys `spectrum`; writes the low corner of `real`.
  void Inverse(cfloat* spectrum, float* real) const;

 private:
  PaddedFft3(int nx, int ny, int m) : nx_(nx), ny_(ny), m_(m) {}
  int nx_, ny_, m_;
  fftwf_plan z_r2c_ = nullptr, y_forward_ = nullptr, x_forward_ = nullptr;
  fftwf_plan x_backward_ = nullptr, y_backward_ = nullptr, z_c2r_ = nullptr;
};

// Plans created so far (all threads), for tests that check plans are reused.
long FftPlansCreated();

}  // namespace umbra::recon
