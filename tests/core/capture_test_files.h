// Shared by the capture reader tests: a capture with every optional part, exact comparisons, and foreign
// files written here with HDF5 and libmatio (Zaragoza, phasor field .mat, LCT MATLAB v7.3).
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

#include "core/capture.h"

namespace umbra::testing {

// A capture with every optional part filled in, for `layout`.
Capture FullCapture(ScanLayout layout);
// The geometry (bit-exact) and the number of bins.
void ExpectSameGeometry(const Capture& a, const Capture& b);
// Everything, bit-exact: geometry, time axis, histograms, raw counts, sensor model, auxiliary arrays, scene
// info, provenance.
void ExpectSameCapture(const Capture& a, const Capture& b);

// A Zaragoza dataset .hdf5 (4 x 2 scan, 2 bounces, 4 bins, value 1000 sx + 100 sy + 10 bounce + t), its data
// in MATLAB (column-major) order or not.
void WriteZaragoza(const std::string& path, bool column_major, bool with_attribute);
// A phasor field .mat (v5): dataset.data [N][T] (MATLAB), laserPos [N][3], cameraPos [1][3], deltat, t0, t =
// T.
void WritePhasorV5(const std::string& path, double unit_scale, bool include_t0 = true);
// An LCT .mat as MATLAB v7.3 writes it (HDF5): rect_data of `matlab_dims` and width 0.25.
void WriteLctV73(const std::string& path, const std::vector<hsize_t>& matlab_dims,
                 const char* cls = "uint16");

}  // namespace umbra::testing
