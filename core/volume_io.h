// `volume.h5` (DESIGN.md section 3): dataset `volume` float32 shaped (X, Y, Z) and 1-D datasets `x`, `y`,
// `z` holding the voxel centres in metres.
#pragma once

#include <string>

#include "core/status.h"
#include "core/volume.h"

namespace umbra {

Status WriteVolume(const Volume& v, const std::string& path);  // atomic
Result<Volume> ReadVolume(const std::string& path);
// True when `path` is an HDF5 file with a `volume` dataset and no capture `H` (what `umbra info` shows).
bool IsVolumeFile(const std::string& path);

}  // namespace umbra
