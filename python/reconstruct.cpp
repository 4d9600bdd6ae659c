// umbra.reconstruct and umbra.Reconstruction: a method of recon/ on a capture, with the depth map, the
// surface mesh and the report `umbra reconstruct` writes (recon::MakeSurfaceProducts), in memory.
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <chrono>
#include <memory>

#include "core/json_io.h"
#include "core/volume_io.h"
#include "python/bindings.h"
#include "python/convert.h"
#include "recon/method.h"
#include "recon/surface.h"
#include "recon/synthesis/synthesis_method.h"

namespace umbra::python {
namespace {

using ReconstructionPtr = std::shared_ptr<Reconstruction>;

// method="synthesis"'s options: `umbra reconstruct --sigma0 --eta --loss` and the rest of SynthesisOptions.
// False when `key` is none of them.
bool SetSynthesisOption(const std::string& key, py::handle value, recon::synthesis::SynthesisOptions* o) {
  if (key == "sigma0") {
    o->sigma0_m = value.cast<double>();
  } else if (key == "eta") {
    o->eta = value.cast<double>();
  } else if (key == "loss") {
    const auto name = value.cast<std::string>();
    if (name == "poisson")
      o->loss = recon::synthesis::SynthesisLoss::kPoisson;
    else if (name == "l2")
      o->loss = recon::synthesis::SynthesisLoss::kL2;
    else
      throw UmbraError(fmt::format("loss '{}': expected poisson or l2", name));
  } else if (key == "levels") {
    o->levels = value.cast<int>();
  } else if (key == "iterations") {
    o->iterations_per_level = value.cast<int>();
  } else if (key == "max_blobs") {
    o->max_blobs = value.cast<int>();
  } else if (key == "init_threshold") {
    o->init_threshold = value.cast<double>();
  } else if (key == "initialisation") {
    o->initialisation = value.cast<std::string>();
  } else {
    return false;
  }
  return true;
}

// The keyword options `umbra reconstruct` has as flags (underscores for dashes).
void SetOption(const std::string& key, py::handle value, recon::ReconOptions* o, recon::SurfaceOptions* s) {
  if (key == "volume") {
    const auto v = value.cast<std::vector<double>>();
    if (v.size() != 6) throw UmbraError("volume: expected (xmin, xmax, ymin, ymax, zmin, zmax)");
    o->volume = Bounds{v[0], v[1], v[2], v[3], v[4], v[5]};
  } else if (key == "voxels") {
    o->voxels = value.cast<int>();
  } else if (key == "downsample") {
    o->downsample = value.cast<int>();
  } else if (key == "gate") {
    o->gate_m = value.cast<double>();
  } else if (key == "auto_gate") {
    o->auto_gate = value.cast<bool>();
  } else if (key == "snr") {  // given: fixed, else measured on the capture (as the CLI)
    o->snr = value.cast<double>();
    o->snr_from_capture = false;
  } else if (key == "retroreflective") {
    o->retroreflective = value.cast<bool>();
  } else if (key == "log_sigma") {
    o->log_sigma_voxels = value.cast<double>();
  } else if (key == "wavelength") {
    o->wavelength_m = value.cast<double>();
  } else if (key == "cycles") {
    o->cycles = value.cast<double>();
  } else if (key == "threads") {
    o->threads = value.cast<int>();
  } else if (key == "use_sensor_model") {
    o->use_sensor_model = value.cast<bool>();
  } else if (key == "threshold") {
    s->threshold = value.cast<double>();
  } else if (key == "noise_sigmas") {
    s->noise_sigmas = value.cast<double>();
  } else if (key == "noise_window") {
    s->noise_window_m = value.cast<double>();
  } else if (key == "min_neighbours") {
    s->min_neighbours = value.cast<int>();
  } else if (key == "neighbour_depth") {
    s->neighbour_depth_m = value.cast<double>();
  } else if (key == "subvoxel") {
    s->subvoxel = value.cast<bool>();
  } else if (key == "surface") {
    const auto name = value.cast<std::string>();
    if (name == "depth")
      s->mesh = recon::SurfaceMesh::kDepth;
    else if (name == "isosurface")
      s->mesh = recon::SurfaceMesh::kIsosurface;
    else
      throw UmbraError(fmt::format("surface '{}': expected depth or isosurface", name));
  } else if (key == "iso_level") {
    s->iso_level = value.cast<double>();
  } else {
    throw UmbraError(fmt::format(
        "reconstruct: unknown option '{}' (volume, voxels, downsample, gate, auto_gate, snr, "
        "retroreflective, log_sigma, wavelength, cycles, threads, use_sensor_model, threshold, noise_sigmas, "
        "noise_window, min_neighbours, neighbour_depth, subvoxel, surface, iso_level; synthesis: sigma0, "
        "eta, "
        "loss, levels, iterations, max_blobs, init_threshold, initialisation)",
        key));
  }
}

ReconstructionPtr Reconstruct(const Capture& capture, const std::string& method_name, py::kwargs kwargs) {
  recon::ReconOptions options;
  recon::synthesis::SynthesisOptions synthesis;
  bool synthesis_given = false;
  auto r = std::make_shared<Reconstruction>();
  for (auto [key, value] : kwargs) {
    const auto name = key.cast<std::string>();
    try {
      if (SetSynthesisOption(name, value, &synthesis))
        synthesis_given = true;
      else
        SetOption(name, value, &options, &r->surface_options);
    } catch (const py::cast_error&) {
      throw UmbraError(fmt::format("reconstruct: option '{}': wrong type", name));
    }
  }
  ThrowIfError(options.Validate());
  ThrowIfError(r->surface_options.Validate());
  auto method = ValueOrThrow(recon::MakeMethod(method_name));
  if (auto* s = dynamic_cast<recon::synthesis::SynthesisMethod*>(method.get())) {
    ThrowIfError(synthesis.Validate());
    *s->mutable_options() = synthesis;
  } else if (synthesis_given) {
    throw UmbraError(
        fmt::format("reconstruct: sigma0, eta, loss, levels, iterations, max_blobs, init_threshold "
                    "and initialisation are options of method='synthesis', not '{}'",
                    method_name));
  }
  const bool noise_sigmas_given = kwargs.contains("noise_sigmas");
  const bool min_neighbours_given = kwargs.contains("min_neighbours");
  py::gil_scoped_release release;
  const auto start = std::chrono::steady_clock::now();
  recon::ReconSummary summary;
  auto volume = method->Reconstruct(capture, options, &summary);
  if (!volume.ok()) throw UmbraError(volume.status().WithContext(method_name).message());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r->volume = std::move(volume).value();
  if (summary.noise_free_volume) {  // as `umbra reconstruct`: no noise statistics on a model's volume
    const recon::SurfaceOptions noise_free = recon::NoiseFreeSurfaceOptions(r->surface_options);
    if (!noise_sigmas_given) r->surface_options.noise_sigmas = noise_free.noise_sigmas;
    if (!min_neighbours_given) r->surface_options.min_neighbours = noise_free.min_neighbours;
  }
  r->products = recon::MakeSurfaceProducts(r->volume, r->surface_options);
  // report.json's content as `umbra reconstruct` writes it (without the input path and file list).
  r->report = summary.ToJson();
  nlohmann::json params = options.ToJson();
  params.update(summary.parameters);
  r->report["parameters"] = params;
  r->report["timings_s"]["reconstruct"] = seconds;
  r->report["surface"] = r->products.surface_report;
  r->report["volume"] = r->products.volume_report;
  return r;
}

// Reads a folder `umbra reconstruct` wrote: volume.h5 and report.json (its surface options).
ReconstructionPtr ReadReconstruction(const std::string& dir) {
  py::gil_scoped_release release;
  auto r = std::make_shared<Reconstruction>();
  r->volume = ValueOrThrow(ReadVolume(dir + "/volume.h5"));
  r->report = ValueOrThrow(ReadJsonFile(dir + "/report.json"));
  const nlohmann::json surface = r->report.value("surface", nlohmann::json::object());
  r->surface_options.threshold = surface.value("threshold", r->surface_options.threshold);
  r->surface_options.subvoxel = surface.value("subvoxel", r->surface_options.subvoxel);
  r->surface_options.noise_sigmas = surface.value("noise_sigmas", r->surface_options.noise_sigmas);
  r->surface_options.noise_window_m = surface.value("noise_window_m", r->surface_options.noise_window_m);
  r->surface_options.min_neighbours = surface.value("min_neighbours", r->surface_options.min_neighbours);
  r->surface_options.neighbour_depth_m =
      surface.value("neighbour_depth_m", r->surface_options.neighbour_depth_m);
  r->surface_options.iso_level = surface.value("iso_level", r->surface_options.iso_level);
  if (surface.value("mesh", "depth") == std::string("isosurface"))
    r->surface_options.mesh = recon::SurfaceMesh::kIsosurface;
  ThrowIfError(r->surface_options.Validate());
  r->products = recon::MakeSurfaceProducts(r->volume, r->surface_options);
  return r;
}

// An image raster (seen from the wall: column 0 at the largest x, row 0 at the largest y) as (X, Y).
py::array_t<float> WallGrid(const Image& image) {
  const int nx = image.width, ny = image.height;
  py::array_t<float> a({nx, ny});
  auto out = a.mutable_unchecked<2>();
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy) out(ix, iy) = image.at(recon::ImageCol(ix, nx), recon::ImageRow(iy, ny));
  return a;
}

py::array_t<float> ImageArray(const Image& image) {
  py::array_t<float> a({image.height, image.width});
  std::copy(image.pixels.begin(), image.pixels.end(), a.mutable_data());
  return a;
}

}  // namespace

void BindReconstruct(py::module_& m) {
  py::class_<Reconstruction, ReconstructionPtr>(m, "Reconstruction", "A reconstructed volume and its surface")
      .def_property_readonly(
          "volume",
          [](py::object self) {
            auto& v = self.cast<Reconstruction&>().volume;
            return py::array_t<float>({v.nx, v.ny, v.nz}, v.values.data(), self);
          },
          "float32 (X, Y, Z), a view of the reconstruction's memory")
      .def_property_readonly("x", [](const Reconstruction& r) { return DoubleArray(r.volume.x); })
      .def_property_readonly("y", [](const Reconstruction& r) { return DoubleArray(r.volume.y); })
      .def_property_readonly("z", [](const Reconstruction& r) { return DoubleArray(r.volume.z); })
      .def_property_readonly(
          "depth", [](const Reconstruction& r) { return WallGrid(r.products.depth.depth); },
          "(X, Y) depth z in metres of the strongest voxel per column, NaN where there is no surface")
      .def_property_readonly(
          "depth_image", [](const Reconstruction& r) { return ImageArray(r.products.depth.depth); },
          "the depth as depth.png shows it, seen from the wall (rows: +y up, columns: +x to the left)")
      .def_property_readonly(
          "mip_image", [](const Reconstruction& r) { return ImageArray(r.products.depth.intensity); },
          "maximum-intensity projection along z, raster as depth_image")
      .def_property_readonly(
          "surface", [](const Reconstruction& r) { return MeshArrays(r.products.mesh); },
          "(vertices (N, 3), faces (F, 3)): the mesh surface.ply holds")
      .def_property_readonly("report", [](const Reconstruction& r) { return JsonToPython(r.report); })
      .def(
          "write",
          [](const Reconstruction& r, const std::string& dir) {
            py::gil_scoped_release release;
            nlohmann::json report = r.report;
            ThrowIfError(recon::WriteReconstruction(dir, r.volume, r.surface_options, &report));
          },
          py::arg("dir"), "Writes the files of `umbra reconstruct` into dir")
      .def("__repr__", [](const Reconstruction& r) {
        return fmt::format("<umbra.Reconstruction {} ({}, {}, {})>", r.report.value("method", ""),
                           r.volume.nx, r.volume.ny, r.volume.nz);
      });

  m.def("reconstruct", &Reconstruct, py::arg("capture"), py::arg("method") = "lct",
        "Reconstructs a capture (`umbra reconstruct`); options as the CLI flags: volume=(6 numbers), "
        "voxels, downsample, gate, auto_gate, snr (unset: measured), retroreflective, log_sigma, "
        "wavelength, cycles, threads, use_sensor_model, threshold, noise_sigmas, noise_window, "
        "min_neighbours, neighbour_depth, subvoxel, surface ('depth' | 'isosurface'), iso_level; "
        "method='synthesis': sigma0 (m), eta, loss ('poisson' | 'l2'), levels, iterations (per level), "
        "max_blobs, init_threshold, initialisation (baseline method)");
  m.def("read_reconstruction", &ReadReconstruction, py::arg("dir"),
        "Reads the volume and report of a folder `umbra reconstruct` wrote");
  m.def("methods", &recon::MethodNames, "the reconstruction methods of this build");
}

}  // namespace umbra::python
