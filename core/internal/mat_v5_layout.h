// The layout of a MATLAB v5 .mat file checked before libmatio reads it (MATLAB "MAT-File Format", v5: a
// 128-byte header, then data elements of an 8-byte tag (type, size) and data padded to 8 bytes; miMATRIX
// elements hold array flags, dimensions, a name and the real (and imaginary) part; miCOMPRESSED elements hold
// one zlib-compressed element). libmatio trusts the dimensions: it reads a truncated variable without
// complaint, fills an array larger than its data, and inflates whatever a compressed element declares.
#pragma once

#include <string>

#include "core/status.h"

namespace umbra {

// Checks that every top-level element ends inside the file, that every numeric array's data holds exactly
// its declared elements (at most kMaxDatasetElements of hdf5_file.h), that compressed elements inflate to
// exactly their declared size within the maximum compression ratio. `bytes` is the whole file.
Status CheckMatV5Layout(const std::string& path, const std::string& bytes);

}  // namespace umbra
