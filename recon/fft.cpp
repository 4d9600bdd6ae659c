#include "recon/internal/fft.h"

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

std::unique_ptr<PaddedFft3> PaddedFft3::Make(int nx, int ny, int m, int threads) {
  std::unique_ptr<PaddedFft3> p(new PaddedFft3(nx, ny, m));
  const int px = 2 * nx, py = 2 * ny, pm = 2 * m, mc = m + 1;
  std::lock_guard<std::mutex> lock(PlannerMutex());
  static const bool threads_ok = fftwf_init_threads() != 0;
  if (threads_ok) fftwf_plan_with_nthreads(threads < 1 ? 1 : threads);
  float* real = static_cast<float*>(fftwf_malloc(sizeof(float) * p->real_size()));
  auto* spec = static_cast<fftwf_complex*>(fftwf_malloc(sizeof(fftwf_complex) * p->complex_size()));
  const unsigned flags = FFTW_ESTIMATE;
  // z: one transform per (x < nx, y < ny) column.
  const fftwf_iodim z_dim = {pm, 1, 1};
  const fftwf_iodim z_many[2] = {{nx, py * pm, py * mc}, {ny, pm, mc}};
  const fftwf_iodim z_many_back[2] = {{nx, py * mc, py * pm}, {ny, mc, pm}};
  p->z_r2c_ = fftwf_plan_guru_dft_r2c(1, &z_dim, 2, z_many, real, spec, flags);
  p->z_c2r_ = fftwf_plan_guru_dft_c2r(1, &z_dim, 2, z_many_back, spec, real, flags);
  // y: in place, one transform per (x < nx, kz).
  const fftwf_iodim y_dim = {py, mc, mc};
  const fftwf_iodim y_many[2] = {{nx, py * mc, py * mc}, {mc, 1, 1}};
  p->y_forward_ = fftwf_plan_guru_dft(1, &y_dim, 2, y_many, spec, spec, FFTW_FORWARD, flags);
  p->y_backward_ = fftwf_plan_guru_dft(1, &y_dim, 2, y_many, spec, spec, FFTW_BACKWARD, flags);
  // x: in place, one transform per (ky, kz).
  const fftwf_iodim x_dim = {px, py * mc, py * mc};
  const fftwf_iodim x_many = {py * mc, 1, 1};
  p->x_forward_ = fftwf_plan_guru_dft(1, &x_dim, 1, &x_many, spec, spec, FFTW_FORWARD, flags);
  p->x_backward_ = fftwf_plan_guru_dft(1, &x_dim, 1, &x_many, spec, spec, FFTW_BACKWARD, flags);
  fftwf_free(real);
  fftwf_free(spec);
  if (!p->z_r2c_ || !p->z_c2r_ || !p->y_forward_ || !p->y_backward_ || !p->x_forward_ || !p->x_backward_)
    return nullptr;
  g_plans_created += 6;
  return p;
}

PaddedFft3::~PaddedFft3() {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  for (fftwf_plan q : {z_r2c_, y_forward_, x_forward_, x_backward_, y_backward_, z_c2r_})
    if (q) fftwf_destroy_plan(q);
}

void PaddedFft3::Forward(float* real, cfloat* spectrum) const {
  const size_t py = 2 * ny_, mc = m_ + 1;
  auto* spec = reinterpret_cast<fftwf_complex*>(spectrum);
  // The lines the z pass does not write are zero: y >= ny of the low x planes, and every x >= nx plane.
  for (int ix = 0; ix < nx_; ++ix)
    std::memset(static_cast<void*>(spec + (ix * py + ny_) * mc), 0, sizeof(fftwf_complex) * ny_ * mc);
  std::memset(static_cast<void*>(spec + nx_ * py * mc), 0, sizeof(fftwf_complex) * nx_ * py * mc);
  fftwf_execute_dft_r2c(z_r2c_, real, spec);
  fftwf_execute_dft(y_forward_, spec, spec);
  fftwf_execute_dft(x_forward_, spec, spec);
}

void PaddedFft3::Inverse(cfloat* spectrum, float* real) const {
  auto* spec = reinterpret_cast<fftwf_complex*>(spectrum);
  fftwf_execute_dft(x_backward_, spec, spec);
  fftwf_execute_dft(y_backward_, spec, spec);
  fftwf_execute_dft_c2r(z_c2r_, spec, real);
}

long FftPlansCreated() { return g_plans_created.load(); }

}  // namespace umbra::recon
