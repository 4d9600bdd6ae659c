// umbra.calibrate: one `umbra calibrate --kind K` fit (calibration/calibrate.h), its part of the sensor
// model as dicts; with out=PATH merged into that cal.json as the CLI does.
#include <pybind11/stl.h>

#include "calibration/calibrate.h"
#include "python/bindings.h"
#include "python/convert.h"

namespace umbra::python {
namespace {

IrfModel IrfModelFromName(const std::string& name) {
  for (IrfModel m : {IrfModel::kGaussian, IrfModel::kEmg, IrfModel::kEmg2, IrfModel::kTable})
    if (name == IrfModelName(m)) return m;
  throw UmbraError("irf_model '" + name + "': expected gaussian, emg, emg2 or table");
}

py::dict Calibrate(const std::string& kind, const std::string& input, const std::string& irf_model,
                   int channel, double max_reduced_chi2, const std::string& out) {
  calibration::CalibrateOptions options;
  options.kind = ValueOrThrow(calibration::ParseCalibrationKind(kind));
  options.input = input;
  options.irf_model = IrfModelFromName(irf_model);
  options.channel = channel;
  options.max_reduced_chi2 = max_reduced_chi2;
  ThrowIfError(options.Validate());
  calibration::CalibrationPart part;
  {
    py::gil_scoped_release release;
    // The model so far: that of `out` when it exists (as the CLI), else the defaults.
    const calibration::CalibrationState state = ValueOrThrow(calibration::ReadCalibrationState(out));
    part = ValueOrThrow(calibration::Calibrate(options, state.model, state.calibrations.contains("irf")));
    if (!out.empty()) ThrowIfError(calibration::MergeCalibration(out, options.kind, input, part));
  }
  py::dict result;
  result["kind"] = kind;
  result["sensor_model"] = JsonToPython(part.sensor_model);
  result["uncertainty"] = JsonToPython(part.uncertainty);
  result["extra"] = JsonToPython(part.extra);
  result["report"] = part.report;
  return result;
}

}  // namespace

void BindCalibrate(py::module_& m) {
  m.def("calibrate", &Calibrate, py::arg("kind"), py::arg("input"), py::kw_only(),
        py::arg("irf_model") = "emg", py::arg("channel") = -1, py::arg("max_reduced_chi2") = 3.0,
        py::arg("out") = "",
        "`umbra calibrate`: kind irf | deadtime | afterpulsing | dark | timing | gain on a recording; "
        "returns {sensor_model, uncertainty, extra, report}; out=cal.json also merges the part into it");
}

}  // namespace umbra::python
