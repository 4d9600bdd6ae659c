// The `umbra._umbra` extension module: Umbra's capture I/O, simulator, reconstruction, evaluation, PTU
// reading and calibration with numpy arrays in and out (docs/python.md). Umbra's errors raise umbra.Error
// with the message the CLI prints; long work runs with the GIL released.
#include <pybind11/pybind11.h>

#include "core/version.h"
#include "python/bindings.h"
#include "python/convert.h"

PYBIND11_MODULE(_umbra, m) {
  namespace py = pybind11;
  using namespace umbra::python;
  m.doc() = "Umbra: non-line-of-sight imaging (captures, simulation, reconstruction, evaluation)";
  m.attr("__version__") = umbra::UmbraVersion();
  py::register_exception<UmbraError>(m, "Error", PyExc_RuntimeError);
  m.attr("Error").attr("__module__") = "umbra";
  BindCapture(m);
  BindSimulate(m);
  BindReconstruct(m);
  BindEvaluate(m);
  BindPtu(m);
  BindCalibrate(m);
  BindDiagnose(m);
}
