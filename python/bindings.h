// One Bind function per area; module.cpp calls them in this order (later areas use earlier classes).
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <vector>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/volume.h"
#include "recon/outputs.h"

namespace umbra::python {
namespace py = pybind11;

void BindCapture(py::module_& m);
void BindSimulate(py::module_& m);
void BindReconstruct(py::module_& m);
void BindEvaluate(py::module_& m);
void BindPtu(py::module_& m);
void BindCalibrate(py::module_& m);
void BindDiagnose(py::module_& m);

// What umbra.reconstruct returns: the volume, the surface options it was processed with, the depth map and
// mesh (as the files of `umbra reconstruct` hold them) and report.json's content.
struct Reconstruction {
  Volume volume;
  recon::SurfaceOptions surface_options;
  recon::SurfaceProducts products;
  nlohmann::json report;
};

// A mesh from a PLY/OBJ path, an umbra.Mesh or a (vertices (N, 3), faces (F, 3)) pair (evaluate.cpp).
Mesh MeshFromPython(py::handle object, const char* what);
// (vertices float64 (N, 3), faces int32 (F, 3)), copied.
py::tuple MeshArrays(const Mesh& mesh);

}  // namespace umbra::python
