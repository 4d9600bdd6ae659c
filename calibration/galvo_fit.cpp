#include "calibration/galvo_fit.h"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/units.h"
#include "drivers/galvo_scanner.h"

namespace umbra::calibration {

namespace {

constexpr double kRadPerDeg = kPi / 180.0;
constexpr double kMetresPerPs = kSpeedOfLight * 1e-12;

// Parameters: [0] mirror z, [1] gain x, [2] gain y, [3] offset x, [4] offset y, [5] skew, [6] time zero,
// [7] mirror separation (m), [8] tilt about the galvo's y axis (deg).
constexpr int kNumParameters = 9;

// The galvo frame tilted about its own y axis: orientation R_y(tilt).
template <typename T>
Eigen::Matrix<T, 3, 3> Tilted(const Eigen::Matrix3d& orientation, const T& tilt_deg) {
  using std::cos;
  using std::sin;
  const T b = tilt_deg * kRadPerDeg;
  Eigen::Matrix<T, 3, 3> ry;
  ry << cos(b), T(0), sin(b), T(0), T(1), T(0), -sin(b), T(0), cos(b);
  return orientation.cast<T>() * ry;
}

template <typename T>
drivers::GalvoRay<T> Trace(const T* p, double mirror_x, double mirror_y, const Eigen::Matrix3d& orientation,
                           double vx, double vy) {
  const Eigen::Matrix<T, 3, 1> mirror(T(mirror_x), T(mirror_y), p[0]);
  const T ax = (p[1] * vx + p[3]) * kRadPerDeg;
  const T ay = (p[2] * vy + p[4] + p[5] * vx) * kRadPerDeg;
  return drivers::TraceGalvoRay<T>(mirror, ax, ay, p[7], Tilted(orientation, p[8]));
}

template <typename T>
T RoundTrip(const T* p, double mirror_x, double mirror_y, const Eigen::Matrix3d& orientation, double vx,
            double vy) {
  return T(2.0) * Trace(p, mirror_x, mirror_y, orientation, vx, vy).path_m / kMetresPerPs + p[6];
}

struct ReturnResidual {
  double mirror_x, mirror_y;
  Eigen::Matrix3d orientation;
  double vx, vy, time_ps;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(time_ps) - RoundTrip(p, mirror_x, mirror_y, orientation, vx, vy);
    return true;
  }
};

std::array<double, kNumParameters> Pack(const GalvoModel& m) {
  return {m.mirror_position.z(), m.gain_x_deg_per_v, m.gain_y_deg_per_v,    m.offset_x_deg, m.offset_y_deg,
          m.skew_deg_per_v,      m.time_zero_ps,     m.mirror_separation_m, m.tilt_deg};
}

GalvoModel Unpack(const double* p, const Eigen::Vector3d& mirror, const Eigen::Matrix3d& orientation) {
  GalvoModel m;
  m.mirror_position = Eigen::Vector3d(mirror.x(), mirror.y(), p[0]);
  m.gain_x_deg_per_v = p[1], m.gain_y_deg_per_v = p[2];
  m.offset_x_deg = p[3], m.offset_y_deg = p[4];
  m.skew_deg_per_v = p[5], m.time_zero_ps = p[6];
  m.mirror_separation_m = p[7];
  m.orientation = orientation;
  m.tilt_deg = p[8];
  return m;
}

// Adds the held time zero's error to the fitted parameters' uncertainty: shifting it by dt shifts every
// residual by -dt, which moves the solution by dt * x, x the least-squares solution of J x = 1 (J the
// residuals' Jacobian in the free parameters, at the solution).
void AddHeldTimeZero(ceres::Problem& problem, const std::vector<int>& held, int n,
                     const GalvoFitOptions& options, std::array<double, kNumParameters>& sigma) {
  ceres::CRSMatrix crs;
  problem.Evaluate(ceres::Problem::EvaluateOptions{}, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int i = crs.rows[r]; i < crs.rows[r + 1]; ++i) jacobian(r, crs.cols[i]) = crs.values[i];
  const Eigen::VectorXd x = jacobian.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(n));
  // The tangent space (SubsetManifold) holds the free parameters in order.
  for (int k = 0, column = 0; k < kNumParameters; ++k) {
    if (std::find(held.begin(), held.end(), k) != held.end()) continue;
    sigma[k] = std::hypot(sigma[k], x[column++] * options.time_zero_sigma_ps);
  }
  sigma[6] = options.time_zero_sigma_ps;
}

}  // namespace

drivers::GalvoGeometry GalvoModel::Geometry() const {
  drivers::GalvoGeometry g;
  g.mirror_position = mirror_position;
  g.mirror_separation_m = mirror_separation_m;
  g.orientation = Tilted(orientation, tilt_deg);
  return g;
}

drivers::MirrorAngles GalvoModel::Angles(double vx, double vy) const {
  return {gain_x_deg_per_v * vx + offset_x_deg, gain_y_deg_per_v * vy + offset_y_deg + skew_deg_per_v * vx};
}

Eigen::Vector3d GalvoModel::WallPoint(double vx, double vy) const {
  return Geometry().AnglesToWall(Angles(vx, vy));
}

double GalvoModel::RoundTripPs(double vx, double vy) const {
  const auto p = Pack(*this);
  return RoundTrip(p.data(), mirror_position.x(), mirror_position.y(), orientation, vx, vy);
}

Status GalvoFitOptions::Validate() const {
  const Eigen::Vector3d axis = initial.orientation.col(2);
  if (!(initial.mirror_position.z() * axis.z() < 0))
    return InvalidArgumentError("galvo fit: the galvo must look at the wall (z = 0) from its side");
  if (initial.gain_x_deg_per_v == 0 || initial.gain_y_deg_per_v == 0)
    return InvalidArgumentError("galvo fit: the initial gains must not be zero");
  if (!(time_zero_sigma_ps >= 0)) return InvalidArgumentError("galvo fit: time_zero_sigma_ps must be >= 0");
  return Status::Ok();
}

std::string GalvoFitSummary::BriefReport() const {
  return fmt::format(
      "mirror z {:.2f} +- {:.2f} mm, gain x {:.5f} +- {:.5f} deg/V, gain y {:.5f} +- {:.5f} deg/V, offset x "
      "{:.4f} +- {:.4f} deg, offset y {:.4f} +- {:.4f} deg, skew {:.5f} +- {:.5f} deg/V, time zero {:.1f} +- "
      "{:.1f} ps, mirror separation {:.2f} +- {:.2f} mm, tilt {:.3f} +- {:.3f} deg; {} "
      "points, rms residual {:.2f} ps",
      model.mirror_position.z() * 1e3, uncertainty.mirror_position.z() * 1e3, model.gain_x_deg_per_v,
      uncertainty.gain_x_deg_per_v, model.gain_y_deg_per_v, uncertainty.gain_y_deg_per_v, model.offset_x_deg,
      uncertainty.offset_x_deg, model.offset_y_deg, uncertainty.offset_y_deg, model.skew_deg_per_v,
      uncertainty.skew_deg_per_v, model.time_zero_ps, uncertainty.time_zero_ps,
      model.mirror_separation_m * 1e3, uncertainty.mirror_separation_m * 1e3, model.tilt_deg,
      uncertainty.tilt_deg, residuals_ps.size(), rms_residual_ps);
}

Result<GalvoFitSummary> FitGalvo(const std::vector<Eigen::Vector2d>& volts,
                                 const std::vector<double>& times_ps, const GalvoFitOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  const int n = static_cast<int>(volts.size());
  if (static_cast<int>(times_ps.size()) != n)
    return InvalidArgumentError(fmt::format("galvo fit: {} commands but {} times", n, times_ps.size()));
  if (n < 16) return InvalidArgumentError(fmt::format("galvo fit: {} points; at least 16 are needed", n));
  const Eigen::Vector3d mirror = options.initial.mirror_position;
  auto p = Pack(options.initial);
  ceres::Problem problem;
  for (int m = 0; m < n; ++m)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ReturnResidual, 1, kNumParameters>(new ReturnResidual{
            mirror.x(), mirror.y(), options.initial.orientation, volts[m].x(), volts[m].y(), times_ps[m]}),
        nullptr, p.data());
  std::vector<int> held;
  if (!options.fit_skew) held.push_back(5);
  if (!options.fit_time_zero) held.push_back(6);
  if (!options.fit_separation) held.push_back(7);
  if (!options.fit_tilt) held.push_back(8);
  if (!held.empty()) problem.SetManifold(p.data(), new ceres::SubsetManifold(kNumParameters, held));
  // The mirror stays on its side of the wall.
  if (mirror.z() < 0)
    problem.SetParameterUpperBound(p.data(), 0, -1e-3);
  else
    problem.SetParameterLowerBound(p.data(), 0, 1e-3);
  problem.SetParameterLowerBound(p.data(), 7, 0.0);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary ss;
  ceres::Solve(so, &problem, &ss);
  if (!ss.IsSolutionUsable()) return InternalError("galvo fit did not converge: " + ss.BriefReport());

  GalvoFitSummary s;
  s.model = Unpack(p.data(), mirror, options.initial.orientation);
  s.residuals_ps.resize(n);
  s.wall_points.resize(n);
  double ss_res = 0;
  for (int m = 0; m < n; ++m) {
    s.residuals_ps[m] = times_ps[m] - s.model.RoundTripPs(volts[m].x(), volts[m].y());
    s.wall_points[m] = s.model.WallPoint(volts[m].x(), volts[m].y());
    ss_res += s.residuals_ps[m] * s.residuals_ps[m];
  }
  s.rms_residual_ps = std::sqrt(ss_res / n);
  // Uncertainty: the covariance of the least-squares fit scaled by the residual variance (the timing noise
  // is estimated from the residuals).
  const int free = kNumParameters - static_cast<int>(held.size());
  const double noise_var = ss_res / std::max(1, n - free);
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = 0;  // a degenerate direction shows as a huge variance, not as none
  ceres::Covariance covariance(co);
  // A rank-deficient fit (parameters the times cannot separate) has no finite uncertainty.
  std::array<double, kNumParameters> sigma;
  sigma.fill(std::numeric_limits<double>::infinity());
  for (int k : held) sigma[k] = 0.0;
  const std::vector<const double*> blocks{p.data()};
  if (covariance.Compute(blocks, &problem)) {
    std::array<double, kNumParameters * kNumParameters> c{};
    covariance.GetCovarianceBlock(p.data(), p.data(), c.data());
    for (int k = 0; k < kNumParameters; ++k)
      sigma[k] = std::sqrt(std::max(0.0, c[k * kNumParameters + k] * noise_var));
  }
  if (!options.fit_time_zero && options.time_zero_sigma_ps > 0)
    AddHeldTimeZero(problem, held, n, options, sigma);
  s.uncertainty = Unpack(sigma.data(), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero());
  return s;
}

}  // namespace umbra::calibration
