// umbra-hdf5-check FILE: the HDF5 header check's child (core/internal/hdf5_header_check.h), a small
// executable that the reader starts with posix_spawn, so that no page tables of a large process are copied
// (a fork cost ~0.2 s per GiB resident). Exit code 0 when every header was read or the library refused the
// file cleanly; a damaged header that crashes libhdf5 kills this process instead of the reader.
#include <cstdio>

#include "core/internal/hdf5_header_read.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: umbra-hdf5-check FILE\n");
    return 2;
  }
  return umbra::h5::ReadAllHeaders(argv[1]);
}
