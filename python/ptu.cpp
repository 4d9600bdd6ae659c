// umbra.read_ptu: a PicoQuant PTU photon stream's raw 32-bit records, its summary (`umbra info --json`) and
// its histograms (`umbra convert FILE.ptu`, optionally with a scan plan).
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <memory>

#include "acquisition/ptu_capture.h"
#include "acquisition/ptu_file.h"
#include "acquisition/ptu_stats.h"
#include "python/bindings.h"
#include "python/convert.h"

namespace umbra::python {
namespace {

struct Ptu {
  std::vector<std::uint32_t> records;
  nlohmann::json summary;
  std::shared_ptr<Capture> capture;
};

std::shared_ptr<Ptu> ReadPtu(const std::string& path, const std::string& plan) {
  py::gil_scoped_release release;
  auto p = std::make_shared<Ptu>();
  auto reader = ValueOrThrow(acquisition::PtuReader::Open(path));
  p->records.resize(reader->info().num_records);
  size_t filled = 0;
  while (filled < p->records.size()) {
    const size_t n = ValueOrThrow(reader->Read(std::span(p->records).subspan(filled)));
    if (n == 0) break;
    filled += n;
  }
  if (filled != p->records.size())
    throw UmbraError(fmt::format("{}: {} of {} records read", path, filled, p->records.size()));
  p->summary = ValueOrThrow(acquisition::DescribePtu(path));
  p->capture = std::make_shared<Capture>(ValueOrThrow(acquisition::PtuToCapture(path, plan)));
  return p;
}

}  // namespace

void BindPtu(py::module_& m) {
  py::class_<Ptu, std::shared_ptr<Ptu>>(m, "Ptu", "A PicoQuant PTU photon stream")
      .def_property_readonly(
          "records",
          [](py::object self) {
            auto& r = self.cast<Ptu&>().records;
            return py::array_t<std::uint32_t>(static_cast<py::ssize_t>(r.size()), r.data(), self);
          },
          "the raw 32-bit TTTR records (uint32, a view)")
      .def_property_readonly(
          "summary", [](const Ptu& p) { return JsonToPython(p.summary); },
          "what `umbra info --json FILE.ptu` prints")
      .def_property_readonly(
          "histograms",
          [](const Ptu& p) {
            const Capture& c = *p.capture;
            py::array_t<std::uint32_t> a({c.num_measurements(), c.time.bins});
            std::copy(c.raw_counts.begin(), c.raw_counts.end(), a.mutable_data());
            return a;
          },
          "uint32 counts (measurements, bins): T3 dtime histograms, T2 stop-since-start times")
      .def_readonly("capture", &Ptu::capture, "the histograms as a Capture (`umbra convert FILE.ptu`)");
  m.def("read_ptu", &ReadPtu, py::arg("path"), py::kw_only(), py::arg("plan") = "",
        "Reads a PTU file: records, summary and histograms (scan points from the plan JSON when given)");
}

}  // namespace umbra::python
