// umbra.diagnose: `umbra diagnose` on a capture in memory (recon/diagnose/diagnose.h): the same reduction,
// fit and effect selection, returning report.json's content; out= also writes the CLI's folder.
#include <fmt/format.h>

#include "python/bindings.h"
#include "python/convert.h"
#include "recon/diagnose/diagnose.h"
#include "recon/diagnose/reduce_capture.h"
#include "recon/diagnose/report_files.h"

namespace umbra::python {
namespace {

// The scene: a reconstruction's surface (as `--recon DIR` takes its surface.ply), or any mesh evaluate takes.
Mesh SceneFromPython(py::handle scene) {
  if (py::isinstance<Reconstruction>(scene)) return scene.cast<const Reconstruction&>().products.mesh;
  return MeshFromPython(scene, "scene");
}

py::object Diagnose(const Capture& recorded, py::object scene, double bic_threshold,
                    double min_deviance_share, int max_effects, int point_step, int downsample, int first_bin,
                    bool visibility, int max_iterations, int threads, const std::string& out) {
  const Mesh mesh = SceneFromPython(scene);
  if (mesh.num_faces() == 0) throw UmbraError("scene: the mesh has no faces");
  recon::diagnose::DiagnoseOptions options;
  options.bic_threshold = bic_threshold;
  options.min_deviance_share = min_deviance_share;
  options.max_effects = max_effects;
  options.accuracy.visibility = visibility;
  options.fit.max_iterations = max_iterations;
  options.fit.threads = threads;
  recon::diagnose::ReduceOptions reduce;
  reduce.point_step = point_step;
  reduce.time_downsample = downsample;
  reduce.first_bin = first_bin;
  nlohmann::json report;
  {
    py::gil_scoped_release release;
    const Capture capture = ValueOrThrow(recon::diagnose::ReduceCapture(recorded, reduce));
    const auto summary = ValueOrThrow(recon::diagnose::Diagnose(capture, mesh, options));
    const nlohmann::json inputs = {
        {"point_step", point_step}, {"downsample", downsample}, {"first_bin", first_bin}};
    if (!out.empty()) ThrowIfError(recon::diagnose::WriteDiagnosis(out, capture, summary, inputs));
    report = recon::diagnose::DiagnosisToJson(summary);
    report["inputs"] = inputs;
  }
  return JsonToPython(report);
}

}  // namespace

void BindDiagnose(py::module_& m) {
  m.def("diagnose", &Diagnose, py::arg("capture"), py::arg("scene"), py::kw_only(),
        py::arg("bic_threshold") = 10.0, py::arg("min_deviance_share") = 0.005, py::arg("max_effects") = 3,
        py::arg("point_step") = 1, py::arg("downsample") = 1, py::arg("first_bin") = 0,
        py::arg("visibility") = false, py::arg("max_iterations") = 40, py::arg("threads") = 0,
        py::arg("out") = "",
        "Names the physics a capture holds beyond its scene's forward model (`umbra diagnose`): scene a "
        "PLY/OBJ path, an umbra.Mesh, (vertices, faces) or a Reconstruction (its surface); returns "
        "report.json's content; out=DIR also writes the CLI's files there");
}

}  // namespace umbra::python
