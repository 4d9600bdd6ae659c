// Uses the installed headers and libraries: builds a capture and prints its size.
#include <cstdio>

#include "umbra/core/capture.h"

int main() {
  umbra::Capture c = umbra::Capture::Zeros(umbra::ScanGeometry::ConfocalGrid({4, 4}, 1.0),
                                           umbra::TimeAxis::FromPath(8, 0.01, 0.0, false));
  if (!c.Validate().ok()) return 1;
  std::printf("%d measurements x %d bins\n", c.num_measurements(), c.time.bins);
  return 0;
}
