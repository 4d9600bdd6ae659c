#include "core/volume_io.h"

#include <fmt/format.h>

#include "core/atomic_file.h"
#include "core/file_paths.h"
#include "core/internal/hdf5_file.h"

namespace umbra {

Status WriteVolume(const Volume& v, const std::string& path) {
  Status valid = v.Validate();
  if (!valid.ok()) return valid.WithContext(path);
  return WriteFileAtomically(path, [&](const std::string& tmp) -> Status {
    UMBRA_ASSIGN_OR_RETURN(h5::File f, h5::File::Create(tmp));
    const auto nx = static_cast<hsize_t>(v.nx), ny = static_cast<hsize_t>(v.ny),
               nz = static_cast<hsize_t>(v.nz);
    UMBRA_RETURN_IF_ERROR(f.Write("volume", {nx, ny, nz}, v.values));
    UMBRA_RETURN_IF_ERROR(f.Write("x", {nx}, v.x));
    UMBRA_RETURN_IF_ERROR(f.Write("y", {ny}, v.y));
    UMBRA_RETURN_IF_ERROR(f.Write("z", {nz}, v.z));
    return f.Close();
  });
}

Result<Volume> ReadVolume(const std::string& path) {
  UMBRA_ASSIGN_OR_RETURN(h5::File f, h5::File::OpenReadOnly(path));
  std::vector<hsize_t> shape;
  UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo info, f.Info("volume"));
  if (info.type_class != H5T_FLOAT && info.type_class != H5T_INTEGER)
    return f.Error("volume", "expected float32 values");
  if (info.shape.size() != 3)
    return f.Error("volume", fmt::format("expected rank 3 (X, Y, Z), got rank {}", info.shape.size()));
  Volume v;
  UMBRA_ASSIGN_OR_RETURN(v.values, f.Read<float>("volume", &shape));
  v.nx = static_cast<int>(shape[0]);
  v.ny = static_cast<int>(shape[1]);
  v.nz = static_cast<int>(shape[2]);
  const char* names[3] = {"x", "y", "z"};
  std::vector<double>* axes[3] = {&v.x, &v.y, &v.z};
  for (int a = 0; a < 3; ++a) {
    std::vector<hsize_t> s;
    UMBRA_ASSIGN_OR_RETURN(*axes[a], f.Read<double>(names[a], &s));
    if (s.size() != 1 || s[0] != shape[a])
      return f.Error(names[a], fmt::format("expected {} voxel centres (1-D), matching 'volume'", shape[a]));
  }
  if (v.nx == 0 || v.ny == 0 || v.nz == 0) return f.Error("volume", "has an empty dimension");
  return v;
}

bool IsVolumeFile(const std::string& path) {
  h5::SilenceErrors();
  if (!CheckRegularFile(path).ok()) return false;
  if (H5Fis_hdf5(path.c_str()) <= 0) return false;
  auto f = h5::File::OpenReadOnly(path);
  return f.ok() && f->Has("volume") && !f->Has("H");
}

}  // namespace umbra
