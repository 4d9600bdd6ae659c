#include "python/convert.h"

#include <fmt/format.h>

namespace umbra::python {

// Through Python's json module: exact for everything report.json and the sensor model hold.
py::object JsonToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(
      j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

nlohmann::json PythonToJson(py::handle object) {
  const std::string text = py::module_::import("json").attr("dumps")(object).cast<std::string>();
  return nlohmann::json::parse(text);
}

std::vector<Eigen::Vector3d> PointsFromArray(py::handle object, const std::string& what,
                                             std::vector<py::ssize_t>* grid) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!a) throw UmbraError(fmt::format("{}: expected an array of points shaped (..., 3)", what));
  if (a.ndim() < 1 || a.shape(a.ndim() - 1) != 3)
    throw UmbraError(fmt::format("{}: expected points shaped (..., 3)", what));
  if (grid) grid->assign(a.shape(), a.shape() + a.ndim() - 1);
  const size_t n = static_cast<size_t>(a.size() / 3);
  std::vector<Eigen::Vector3d> points(n);
  const double* p = a.data();
  for (size_t i = 0; i < n; ++i) {
    points[i] = Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    if (!points[i].allFinite())
      throw UmbraError(fmt::format("{}: holds a coordinate that is not finite", what));
  }
  return points;
}

py::array_t<double> PointsToArray(const std::vector<Eigen::Vector3d>& points, std::vector<py::ssize_t> grid) {
  grid.push_back(3);
  py::array_t<double> a(grid);
  double* out = a.mutable_data();
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = points[i][k];
  return a;
}

Eigen::Vector3d Vector3FromPython(py::handle v, const std::string& what) {
  const std::vector<Eigen::Vector3d> p = PointsFromArray(v, what);
  if (p.size() != 1) throw UmbraError(fmt::format("{}: expected three numbers x, y, z", what));
  return p[0];
}

py::array_t<double> DoubleArray(const std::vector<double>& values) {
  py::array_t<double> a(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

}  // namespace umbra::python
