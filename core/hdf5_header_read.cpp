#include "core/internal/hdf5_header_read.h"

#include <hdf5.h>

namespace umbra::h5 {
namespace {

herr_t ReadAttributeHeader(hid_t object, const char* name, const H5A_info_t*, void*) {
  const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
  if (a < 0) return 0;
  const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
  if (type >= 0) H5Tclose(type);
  if (space >= 0) H5Sclose(space);
  H5Aclose(a);
  return 0;
}

herr_t ReadObjectHeader(hid_t location, const char* name, const H5O_info_t* info, void*) {
  const hid_t object = H5Oopen(location, name, H5P_DEFAULT);
  if (object < 0) return 0;
  if (info->type == H5O_TYPE_DATASET) {
    const hid_t type = H5Dget_type(object), space = H5Dget_space(object), plist = H5Dget_create_plist(object);
    if (type >= 0) H5Tclose(type);
    if (space >= 0) H5Sclose(space);
    if (plist >= 0) {
      H5Pget_layout(plist);
      H5Pget_nfilters(plist);
      H5Pclose(plist);
    }
  }
  hsize_t at = 0;
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_NATIVE, &at, ReadAttributeHeader, nullptr);
  H5Oclose(object);
  return 0;
}

}  // namespace

int ReadAllHeaders(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f >= 0) H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, ReadObjectHeader, nullptr);
  return 0;  // a file the library refuses cleanly is the reader's to report
}

}  // namespace umbra::h5
