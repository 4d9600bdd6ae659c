// Numeric arrays from MATLAB .mat files: v5 / v7 through libmatio, v7.3 (an HDF5 file) through HDF5.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace umbra {

// A real numeric MATLAB array. `dims` in MATLAB order (dim1, dim2, ...; at least 2), `values` in MATLAB's
// column-major order (dim1 fastest), converted to double (exact for every integer class up to 32 bits).
struct MatArray {
  std::vector<size_t> dims;
  std::vector<double> values;
  std::string class_name;  // MATLAB class: "double", "single", "uint16", "int32", ...

  size_t numel() const { return values.size(); }
  // Element (i, j) / (i, j, k), 0-based MATLAB subscripts.
  double at(size_t i, size_t j) const { return values[i + dims[0] * j]; }
  double at(size_t i, size_t j, size_t k) const { return values[i + dims[0] * (j + dims[1] * k)]; }
};

// True when the file is MATLAB v7.3 (HDF5 container) rather than v5.
bool IsMatV73(const std::string& path);

// Reads variable `name`; `name` may be "struct.field" to read a field of a scalar struct. Errors name the
// file and the variable (missing, not numeric, complex, sparse, truncated file).
Result<MatArray> ReadMatArray(const std::string& path, const std::string& name);

// Names of the top-level variables of a .mat file.
Result<std::vector<std::string>> ListMatVariables(const std::string& path);

}  // namespace umbra
