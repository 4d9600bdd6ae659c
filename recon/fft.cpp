#include "recon/fft.h"

#include <fftw3.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <numeric>

namespace umbra::recon {
namespace {

std::mutex& PlannerMutex() {
  static std::mutex mutex;
  return mutex;
}

std::atomic<long> g_plans_created{0};

}  // namespace

template <typename T>
void FftwBuffer<T>::Zero() {
  if (data_) std::memset(static_cast<void*>(data_), 0, sizeof(T) * n_);
}
template class FftwBuffer<float>;
template class FftwBuffer<cfloat>;

size_t FftPlan::RealSize(const std::vector<int>& dims) {
  return std::accumulate(dims.begin(), dims.end(), size_t{1}, [](size_t a, int d) { return a * d; });
}

size_t FftPlan::ComplexSize(const std::vector<int>& dims) {
  return RealSize(dims) / dims.back() * (dims.back() / 2 + 1);
}

std::unique_ptr<FftPlan> FftPlan::Make(Kind kind, std::vector<int> dims, int threads, int howmany,
                                       bool in_place) {
  std::unique_ptr<FftPlan> p(new FftPlan(kind, std::move(dims), threads < 1 ? 1 : threads));
  std::lock_guard<std::mutex> lock(PlannerMutex());
  static const bool threads_ok = fftwf_init_threads() != 0;
  if (threads_ok) fftwf_plan_with_nthreads(p->threads_);
  int* dims_data = p->dims_.data();
  const int rank = static_cast<int>(p->dims_.size());
  const size_t real_size = RealSize(p->dims_);
  const size_t complex_size = ComplexSize(p->dims_);
  // Scratch arrays only fix alignment and strides for planning (FFTW_ESTIMATE does not touch them).
  const size_t scratch = std::max(real_size * sizeof(float), real_size * sizeof(cfloat)) * howmany;
  void* a = fftwf_malloc(scratch);
  void* b = in_place ? a : fftwf_malloc(scratch);
  const unsigned flags = FFTW_ESTIMATE;
  switch (kind) {
    case Kind::kR2C:
      p->plan_ = fftwf_plan_many_dft_r2c(rank, dims_data, howmany, static_cast<float*>(a), nullptr, 1,
                                         static_cast<int>(real_size), static_cast<fftwf_complex*>(b), nullptr,
                                         1, static_cast<int>(complex_size), flags);
      break;
    case Kind::kC2R:
      p->plan_ = fftwf_plan_many_dft_c2r(rank, dims_data, howmany, static_cast<fftwf_complex*>(a), nullptr, 1,
                                         static_cast<int>(complex_size), static_cast<float*>(b), nullptr, 1,
                                         static_cast<int>(real_size), flags);
      break;
    case Kind::kC2CForward:
    case Kind::kC2CBackward:
      p->plan_ = fftwf_plan_many_dft(rank, dims_data, howmany, static_cast<fftwf_complex*>(a), nullptr, 1,
                                     static_cast<int>(real_size), static_cast<fftwf_complex*>(b), nullptr, 1,
                                     static_cast<int>(real_size),
                                     kind == Kind::kC2CForward ? FFTW_FORWARD : FFTW_BACKWARD, flags);
      break;
  }
  fftwf_free(a);
  if (b != a) fftwf_free(b);
  if (!p->plan_) return nullptr;
  ++g_plans_created;
  return p;
}

FftPlan::~FftPlan() {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  if (plan_) fftwf_destroy_plan(plan_);
}

void FftPlan::Execute(float* in, cfloat* out) const {
  fftwf_execute_dft_r2c(plan_, in, reinterpret_cast<fftwf_complex*>(out));
}
void FftPlan::Execute(cfloat* in, float* out) const {
  fftwf_execute_dft_c2r(plan_, reinterpret_cast<fftwf_complex*>(in), out);
}
void FftPlan::Execute(cfloat* in, cfloat* out) const {
  fftwf_execute_dft(plan_, reinterpret_cast<fftwf_complex*>(in), reinterpret_cast<fftwf_complex*>(out));
}

long FftPlansCreated() { return g_plans_created.load(); }

}  // namespace umbra::recon
