#include "core/mat_file.h"
#include "core/file_paths.h"

#include <fmt/format.h>
#include <matio.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>

#include "core/internal/hdf5_file.h"
#include "core/internal/mat_v5_layout.h"

namespace umbra {

namespace {

// libmatio reports problems through a log function; keep its last message for our error instead of letting
// it print to stderr.
thread_local std::string g_matio_message;
void MatioLog(int, char* message) { g_matio_message = message ? message : ""; }
void InstallMatioLog() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("umbra", MatioLog); });
}

// The first line of libmatio's last message (it may append HDF5's error stack on further lines).
std::string MatioDetail() {
  std::string m = g_matio_message;
  g_matio_message.clear();
  m = m.substr(0, m.find('\n'));
  return m.empty() ? "" : " (" + m + ")";
}

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarFreer>;

const char* MatClassName(matio_classes c) {
  switch (c) {
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_FUNCTION:
      return "function";
    case MAT_C_OBJECT:
      return "object";
    default:
      return "unknown";
  }
}

template <typename T>
void CopyAs(const void* data, size_t n, std::vector<double>& out) {
  const T* p = static_cast<const T*>(data);
  out.resize(n);
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
}

Status CheckFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path + ": file not found");
  if (fs::is_directory(path, ec)) return FormatError(path + ": is a folder, not a .mat file");
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  if (fs::file_size(path, ec) == 0) return FormatError(path + ": file is empty");
  return Status::Ok();
}

// libmatio trusts a file's sizes: check the layout first (core/mat_v5_layout.h).
Status CheckV5Elements(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return CheckMatV5Layout(path, bytes);
}

Result<MatPtr> OpenV5(const std::string& path) {
  InstallMatioLog();
  UMBRA_RETURN_IF_ERROR(CheckV5Elements(path));
  MatPtr mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) return FormatError(path + ": not a MATLAB .mat file (or truncated)" + MatioDetail());
  return mat;
}

Result<MatArray> ReadV5(const std::string& path, const std::string& name) {
  UMBRA_ASSIGN_OR_RETURN(MatPtr mat, OpenV5(path));
  const size_t dot = name.find('.');
  const std::string top = name.substr(0, dot);
  const std::string where = fmt::format("{}: variable '{}'", path, name);
  VarPtr var(Mat_VarRead(mat.get(), top.c_str()));
  if (!var) {
    const std::string detail = MatioDetail();
    // Distinguish a missing variable from one that cannot be read.
    VarPtr info(Mat_VarReadInfo(mat.get(), top.c_str()));
    if (!info) return NotFoundError(fmt::format("{}: variable '{}' is missing{}", path, top, detail));
    return FormatError(
        fmt::format("{}: variable '{}' cannot be read (truncated or damaged){}", path, top, detail));
  }
  matvar_t* v = var.get();
  if (dot != std::string::npos) {
    if (v->class_type != MAT_C_STRUCT)
      return FormatError(fmt::format("{}: variable '{}' is a {}, expected a struct", path, top,
                                     MatClassName(v->class_type)));
    const std::string field = name.substr(dot + 1);
    v = Mat_VarGetStructFieldByName(var.get(), field.c_str(), 0);
    if (!v) return NotFoundError(fmt::format("{}: struct '{}' has no field '{}'", path, top, field));
  }
  if (v->isComplex) return FormatError(where + ": is complex, expected real numbers");
  if (v->class_type == MAT_C_SPARSE) return FormatError(where + ": is sparse, expected a full array");
  MatArray out;
  out.class_name = MatClassName(v->class_type);
  out.dims.assign(v->dims, v->dims + v->rank);
  size_t n = 1;
  for (size_t d : out.dims) n *= d;
  if (n > 0 && !v->data) return FormatError(where + ": has no data (truncated file?)");
  switch (v->class_type) {
    case MAT_C_DOUBLE:
    case MAT_C_SINGLE:
    case MAT_C_INT8:
    case MAT_C_UINT8:
    case MAT_C_INT16:
    case MAT_C_UINT16:
    case MAT_C_INT32:
    case MAT_C_UINT32:
    case MAT_C_INT64:
    case MAT_C_UINT64:
      break;
    default:
      return FormatError(fmt::format("{}: is a {}, expected a numeric array", where, out.class_name));
  }
  if (n > 0) {
    switch (v->data_type) {
      case MAT_T_DOUBLE:
        CopyAs<double>(v->data, n, out.values);
        break;
      case MAT_T_SINGLE:
        CopyAs<float>(v->data, n, out.values);
        break;
      case MAT_T_INT8:
        CopyAs<std::int8_t>(v->data, n, out.values);
        break;
      case MAT_T_UINT8:
        CopyAs<std::uint8_t>(v->data, n, out.values);
        break;
      case MAT_T_INT16:
        CopyAs<std::int16_t>(v->data, n, out.values);
        break;
      case MAT_T_UINT16:
        CopyAs<std::uint16_t>(v->data, n, out.values);
        break;
      case MAT_T_INT32:
        CopyAs<std::int32_t>(v->data, n, out.values);
        break;
      case MAT_T_UINT32:
        CopyAs<std::uint32_t>(v->data, n, out.values);
        break;
      case MAT_T_INT64:
        CopyAs<std::int64_t>(v->data, n, out.values);
        break;
      case MAT_T_UINT64:
        CopyAs<std::uint64_t>(v->data, n, out.values);
        break;
      default:
        return FormatError(where + ": unsupported element type");
    }
  }
  return out;
}

Result<MatArray> ReadV73(const std::string& path, const std::string& name) {
  UMBRA_ASSIGN_OR_RETURN(h5::File file, h5::File::OpenReadOnly(path));
  std::string h5name = "/" + name;
  std::replace(h5name.begin(), h5name.end(), '.', '/');
  const std::string where = fmt::format("{}: variable '{}'", path, name);
  if (!file.Has(h5name)) return NotFoundError(where + " is missing");
  if (file.IsGroup(h5name)) return FormatError(where + ": is a struct or cell, expected a numeric array");
  auto cls = file.ReadStringAttribute(h5name, "MATLAB_class");
  MatArray out;
  out.class_name = cls.ok() ? *cls : "double";
  static const char* kNumeric[] = {"double", "single", "int8",  "uint8",  "int16",  "uint16",
                                   "int32",  "uint32", "int64", "uint64", "logical"};
  if (std::find_if(std::begin(kNumeric), std::end(kNumeric),
                   [&](const char* c) { return out.class_name == c; }) == std::end(kNumeric))
    return FormatError(fmt::format("{}: is a {}, expected a numeric array", where, out.class_name));
  UMBRA_ASSIGN_OR_RETURN(h5::DatasetInfo info, file.Info(h5name));
  if (info.type_class == H5T_COMPOUND) return FormatError(where + ": is complex, expected real numbers");
  if (H5Aexists_by_name(file.id(), h5name.c_str(), "MATLAB_empty", H5P_DEFAULT) > 0) {
    out.dims = {0, 0};
    return out;
  }
  std::vector<hsize_t> shape;
  UMBRA_ASSIGN_OR_RETURN(out.values, file.Read<double>(h5name, &shape));
  // MATLAB writes column-major arrays: HDF5 sees the dimensions reversed.
  out.dims.assign(shape.rbegin(), shape.rend());
  while (out.dims.size() < 2) out.dims.push_back(1);
  return out;
}

}  // namespace

bool IsMatV73(const std::string& path) {
  h5::SilenceErrors();
  if (!CheckRegularFile(path).ok()) return false;
  return H5Fis_hdf5(path.c_str()) > 0;
}

Result<MatArray> ReadMatArray(const std::string& path, const std::string& name) {
  UMBRA_RETURN_IF_ERROR(CheckFile(path));
  return IsMatV73(path) ? ReadV73(path, name) : ReadV5(path, name);
}

Result<std::vector<std::string>> ListMatVariables(const std::string& path) {
  UMBRA_RETURN_IF_ERROR(CheckFile(path));
  std::vector<std::string> names;
  if (IsMatV73(path)) {
    UMBRA_ASSIGN_OR_RETURN(h5::File file, h5::File::OpenReadOnly(path));
    UMBRA_ASSIGN_OR_RETURN(std::vector<std::string> all, file.List("/"));
    for (const std::string& n : all)
      if (n != "#refs#" && n != "#subsystem#") names.push_back(n);
    return names;
  }
  UMBRA_ASSIGN_OR_RETURN(MatPtr mat, OpenV5(path));
  while (true) {
    VarPtr v(Mat_VarReadNextInfo(mat.get()));
    if (!v) break;
    if (v->name) names.push_back(v->name);
  }
  MatioDetail();
  return names;
}

}  // namespace umbra
