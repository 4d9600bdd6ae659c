#include "tests/acquisition/fuzz/readers_fuzz_target.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "acquisition/scan_plan.h"
#include "core/internal/mat_v5_layout.h"
#include "core/mesh_io.h"
#include "core/sensor_model.h"

namespace umbra::acquisition::fuzz {

namespace {

// An error must be one line naming the file.
Status Checked(const Status& s, const std::string& name) {
  if (!s.ok() &&
      (s.message().find(name) == std::string::npos || s.message().find('\n') != std::string::npos)) {
    std::fprintf(stderr, "bad error message: %s\n", s.message().c_str());
    std::abort();
  }
  return s;
}

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "broken invariant: %s\n", what);
    std::abort();
  }
}

}  // namespace

Status FuzzReaderBytes(const std::uint8_t* data, size_t size) {
  if (size == 0) return Status::Ok();
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 5) {
    case 0:
    case 1: {
      const std::string path =
          "/tmp/umbra-fuzz-" + std::to_string(::getpid()) + (data[0] % 5 == 0 ? ".ply" : ".obj");
      std::ofstream(path, std::ios::binary) << bytes;
      auto mesh = ReadMesh(path);
      std::remove(path.c_str());
      if (mesh.ok()) Require(mesh->Validate().ok(), "an accepted mesh validates");
      return Checked(mesh.status(), "umbra-fuzz-");
    }
    case 2: {
      const nlohmann::json j = nlohmann::json::parse(bytes, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded()) return FormatError("not JSON");
      auto model = SensorModelFromJson(j, "fuzz.json");
      if (model.ok()) Require(model->Validate().ok(), "an accepted sensor model validates");
      return Checked(model.status(), "fuzz.json");
    }
    case 3: {
      const nlohmann::json j = nlohmann::json::parse(bytes, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded()) return FormatError("not JSON");
      auto plan = ParseScanPlan(j, "plan.json");
      if (plan.ok()) Require(plan->Validate().ok(), "an accepted plan validates");
      return Checked(plan.status(), "plan.json");
    }
    default:
      return Checked(CheckMatV5Layout("fuzz.mat", bytes), "fuzz.mat");
  }
}

}  // namespace umbra::acquisition::fuzz
