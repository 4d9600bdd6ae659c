// umbra.Mesh and umbra.evaluate: a reconstruction's depth map against a ground-truth mesh (`umbra evaluate`,
// recon/evaluate.h).
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>

#include "core/mesh_io.h"
#include "python/bindings.h"
#include "python/convert.h"
#include "recon/evaluate.h"

namespace umbra::python {

py::tuple MeshArrays(const Mesh& mesh) {
  py::array_t<std::int32_t> faces({static_cast<py::ssize_t>(mesh.faces.size()), py::ssize_t{3}});
  auto f = faces.mutable_unchecked<2>();
  for (size_t i = 0; i < mesh.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) f(i, k) = mesh.faces[i][k];
  return py::make_tuple(PointsToArray(mesh.vertices, {static_cast<py::ssize_t>(mesh.vertices.size())}),
                        faces);
}

Mesh MeshFromPython(py::handle object, const char* what) {
  if (py::isinstance<py::str>(object)) {
    const auto path = object.cast<std::string>();
    py::gil_scoped_release release;
    return ValueOrThrow(ReadMesh(path));
  }
  if (py::isinstance<Mesh>(object)) return object.cast<const Mesh&>();
  if (py::isinstance<py::tuple>(object) && py::len(object) == 2) {
    const auto pair = py::reinterpret_borrow<py::tuple>(object);
    const py::object vertices = pair[0], face_indices = pair[1];
    Mesh mesh;
    mesh.vertices = PointsFromArray(vertices, fmt::format("{} vertices", what));
    auto faces = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(face_indices);
    if (!faces || faces.ndim() != 2 || faces.shape(1) != 3)
      throw UmbraError(fmt::format("{} faces: expected integers shaped (F, 3)", what));
    for (py::ssize_t i = 0; i < faces.shape(0); ++i)
      mesh.faces.emplace_back(faces.at(i, 0), faces.at(i, 1), faces.at(i, 2));
    ThrowIfError(mesh.Validate());
    return mesh;
  }
  throw UmbraError(fmt::format("{}: expected a mesh file path, an umbra.Mesh or (vertices, faces)", what));
}

void BindEvaluate(py::module_& m) {
  py::class_<Mesh, std::shared_ptr<Mesh>>(m, "Mesh", "A triangle mesh in wall coordinates (metres)")
      .def(py::init([](py::object vertices, py::object faces) {
             return std::make_shared<Mesh>(MeshFromPython(py::make_tuple(vertices, faces), "Mesh"));
           }),
           py::arg("vertices"), py::arg("faces"))
      .def_property_readonly(
          "vertices",
          [](const Mesh& mesh) -> py::object { return PointsToArray(mesh.vertices, {mesh.num_vertices()}); })
      .def_property_readonly("faces",
                             [](const Mesh& mesh) -> py::object {
                               const py::tuple arrays = MeshArrays(mesh);
                               return arrays[1];
                             })
      .def(
          "write",
          [](const Mesh& mesh, const std::string& path) {
            py::gil_scoped_release release;
            ThrowIfError(WritePly(mesh, path));
          },
          py::arg("path"), "Writes a binary PLY")
      .def("__repr__", [](const Mesh& mesh) {
        return fmt::format("<umbra.Mesh {} vertices, {} faces>", mesh.num_vertices(), mesh.num_faces());
      });
  m.def(
      "read_mesh",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return std::make_shared<Mesh>(ValueOrThrow(ReadMesh(path)));
      },
      py::arg("path"));

  m.def(
      "evaluate",
      [](const Reconstruction& r, py::object truth_mesh) {
        const Mesh mesh = MeshFromPython(truth_mesh, "truth_mesh");
        if (mesh.num_faces() == 0) throw UmbraError("truth_mesh: the mesh has no faces");
        recon::Evaluation e;
        {
          py::gil_scoped_release release;
          const Volume& v = r.volume;
          const Image truth = recon::TruthDepthMap(mesh, v.x, v.y);
          e = recon::EvaluateDepth(r.products.depth.depth, truth,
                                   std::abs(v.voxel_size_x() * v.voxel_size_y()));
        }
        return JsonToPython(e.ToJson());
      },
      py::arg("reconstruction"), py::arg("truth_mesh"),
      "Coverage, depth error and excess area of a reconstruction against a mesh (`umbra evaluate`); "
      "truth_mesh: a PLY/OBJ path, an umbra.Mesh or (vertices, faces)");
}

}  // namespace umbra::python
