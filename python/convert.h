// Shared by the binding files: Umbra's Status as the Python exception umbra.Error (the same one-line message
// the CLI prints), JSON <-> Python objects, and wall points <-> numpy arrays.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::python {
namespace py = pybind11;

// Thrown from C++ and translated to umbra.Error (a RuntimeError subclass) by module.cpp.
class UmbraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline void ThrowIfError(const Status& status) {
  if (!status.ok()) throw UmbraError(status.message());
}
template <typename T>
T ValueOrThrow(Result<T> result) {
  ThrowIfError(result.status());
  return std::move(result).value();
}

py::object JsonToPython(const nlohmann::json& j);
nlohmann::json PythonToJson(py::handle object);

// (n, 3) float64 array -> points; `what` names the argument in errors. `grid` receives the shape without the
// trailing 3 (e.g. {Sx, Sy}).
std::vector<Eigen::Vector3d> PointsFromArray(py::handle array, const std::string& what,
                                             std::vector<py::ssize_t>* grid = nullptr);
// Points -> a float64 array shaped `grid` + (3,), copied.
py::array_t<double> PointsToArray(const std::vector<Eigen::Vector3d>& points, std::vector<py::ssize_t> grid);
Eigen::Vector3d Vector3FromPython(py::handle v, const std::string& what);

py::array_t<double> DoubleArray(const std::vector<double>& values);

}  // namespace umbra::python
