#include "tests/sim/sim_test_util.h"

#include <Eigen/Geometry>

namespace umbra::sim::testing {

Mesh Square(const Eigen::Vector3d& centre, double size, double tilt_deg) {
  Mesh m;
  const double h = size / 2;
  m.vertices = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  m.faces = {{0, 2, 1}, {0, 3, 2}};  // normal -z
  m.Rotate(Eigen::AngleAxisd(tilt_deg * kPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix(),
           Eigen::Vector3d::Zero());
  m.Translate(centre);
  return m;
}

Capture ConfocalCapture(int n, double wall_size_m, int bins, double bin_width_m, double path_start_m) {
  return Capture::Zeros(ScanGeometry::ConfocalGrid({n, n}, wall_size_m),
                        TimeAxis::FromPath(bins, bin_width_m, path_start_m, false));
}

double RelativeL2(std::span<const float> a, std::span<const float> b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    den += double(b[i]) * b[i];
  }
  return std::sqrt(num / den);
}

double Sum(std::span<const float> a) {
  double s = 0;
  for (float v : a) s += v;
  return s;
}

}  // namespace umbra::sim::testing
