// The work of the HDF5 header check (core/internal/hdf5_header_check.h), in the checker executable
// (core/hdf5_header_checker.cpp) or, where that is missing, in a forked child: open `path` and read every
// object's header (each dataset's type, dataspace and creation properties, each attribute's). Returns 0,
// also when the library refuses the file cleanly (the reader then says why); a damaged header that makes
// libhdf5 fault or hang ends the process doing this, which is the point.
#pragma once

#include <string>

namespace umbra::h5 {

int ReadAllHeaders(const std::string& path);

}  // namespace umbra::h5
