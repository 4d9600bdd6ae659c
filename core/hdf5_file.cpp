#include "core/internal/hdf5_file.h"
#include "core/file_paths.h"
#include "core/internal/hdf5_header_check.h"

#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>

namespace umbra::h5 {

void SilenceErrors() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

template <>
hid_t NativeType<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t NativeType<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t NativeType<std::int8_t>() {
  return H5T_NATIVE_INT8;
}
template <>
hid_t NativeType<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t NativeType<std::int16_t>() {
  return H5T_NATIVE_INT16;
}
template <>
hid_t NativeType<std::uint16_t>() {
  return H5T_NATIVE_UINT16;
}
template <>
hid_t NativeType<std::int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t NativeType<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
hid_t NativeType<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
hid_t NativeType<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}

namespace {

const char* ClassName(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER:
      return "integer";
    case H5T_FLOAT:
      return "float";
    case H5T_STRING:
      return "string";
    case H5T_BITFIELD:
      return "bitfield";
    case H5T_OPAQUE:
      return "opaque";
    case H5T_COMPOUND:
      return "compound";
    case H5T_REFERENCE:
      return "reference";
    case H5T_ENUM:
      return "enum";
    case H5T_VLEN:
      return "variable-length";
    case H5T_ARRAY:
      return "array";
    default:
      return "unknown";
  }
}

std::vector<std::string> SplitPath(const std::string& name) {
  std::vector<std::string> parts;
  std::string cur;
  for (char ch : name) {
    if (ch == '/') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  return parts;
}

// Converts `n` enum/integer elements of `size` bytes and signedness `is_signed` to doubles.
std::vector<double> IntegersFromBytes(const std::vector<unsigned char>& bytes, size_t n, size_t size,
                                      bool is_signed) {
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char* p = bytes.data() + i * size;
    switch (size) {
      case 1:
        out[i] = is_signed ? double(*reinterpret_cast<const std::int8_t*>(p)) : double(*p);
        break;
      case 2: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        out[i] = is_signed ? double(static_cast<std::int16_t>(v)) : double(v);
        break;
      }
      case 4: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        out[i] = is_signed ? double(static_cast<std::int32_t>(v)) : double(v);
        break;
      }
      default: {
        std::uint64_t v;
        std::memcpy(&v, p, 8);
        out[i] = is_signed ? double(static_cast<std::int64_t>(v)) : double(v);
        break;
      }
    }
  }
  return out;
}

// libhdf5 trusts a variable-length string's global heap: a damaged file overruns its buffer (the object is
// copied into one sized by the string's stored length) or loops for ever. So a contiguous string dataset is
// read here from the file's bytes: the descriptor (length, heap collection address, object index; HDF5 file
// format spec, "Global Heap"), then the object of exactly that length inside its collection. nullopt: not a
// layout this reads (compact or chunked storage, other address sizes); HDF5 reads those.
Result<std::optional<std::string>> ReadVariableString(const std::string& path, hid_t file, hid_t dataset,
                                                      const std::string& where) {
  const haddr_t at = H5Dget_offset(dataset);
  if (at == HADDR_UNDEF) return std::optional<std::string>();
  Handle fcpl(H5Fget_create_plist(file), H5Pclose);
  size_t sizeof_addr = 0, sizeof_size = 0;
  hsize_t userblock = 0;
  if (!fcpl.valid() || H5Pget_sizes(fcpl.get(), &sizeof_addr, &sizeof_size) < 0 ||
      H5Pget_userblock(fcpl.get(), &userblock) < 0 || sizeof_addr != 8 || sizeof_size != 8)
    return std::optional<std::string>();
  std::ifstream in(path, std::ios::binary);
  auto read = [&](std::uint64_t offset, size_t n) {
    std::string b(n, '\0');
    in.clear();
    in.seekg(static_cast<std::streamoff>(offset));
    in.read(b.data(), static_cast<std::streamsize>(n));
    if (static_cast<size_t>(in.gcount()) != n) b.clear();
    return b;
  };
  auto u = [](const std::string& b, size_t at, size_t n) {
    std::uint64_t v = 0;
    std::memcpy(&v, b.data() + at, n);
    return v;
  };
  const std::string desc = read(at, 16);
  const Status damaged =
      FormatError(where + ": the variable-length string is damaged (its heap entry does not match)");
  if (desc.empty()) return damaged;
  const std::uint64_t length = u(desc, 0, 4), heap = u(desc, 4, 8), index = u(desc, 12, 4);
  if (length == 0 && heap == 0) return std::optional<std::string>(std::string());  // an empty string
  const std::string head = read(userblock + heap, 16);
  if (head.size() != 16 || head.compare(0, 4, "GCOL") != 0) return damaged;
  const std::uint64_t size = u(head, 8, 8);
  if (size < 16 || size > (std::uint64_t{1} << 28)) return damaged;
  const std::string collection = read(userblock + heap, static_cast<size_t>(size));
  if (collection.empty()) return damaged;
  for (size_t obj = 16; obj + 16 <= collection.size();) {
    const std::uint64_t id = u(collection, obj, 2), bytes = u(collection, obj + 8, 8);
    if (id == 0) break;  // free space
    if (id == index) {
      if (bytes != length || obj + 16 + bytes > collection.size()) return damaged;
      std::string text = collection.substr(obj + 16, static_cast<size_t>(bytes));
      text.resize(std::min(text.size(), text.find('\0')));
      return std::optional<std::string>(std::move(text));
    }
    if (bytes > collection.size()) return damaged;
    obj += 16 + static_cast<size_t>((bytes + 7) / 8 * 8);
  }
  return damaged;
}

// Reads a string from an open dataset or attribute (`is_attribute`) of string type `ftype`.
Result<std::string> ReadStringFrom(hid_t obj, hid_t ftype, hid_t space, bool is_attribute,
                                   const std::string& where) {
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n != 1) return FormatError(fmt::format("{}: expected one string, got {}", where, n));
  if (H5Tis_variable_str(ftype) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(ftype));
    char* text = nullptr;
    const herr_t rc = is_attribute ? H5Aread(obj, mem.get(), &text)
                                   : H5Dread(obj, mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text);
    if (rc < 0) return FormatError(where + ": cannot read the string (truncated file?)");
    std::string s = text ? text : "";
    H5free_memory(text);
    return s;
  }
  const size_t size = H5Tget_size(ftype);
  constexpr size_t kMaxStringBytes = size_t{1} << 24;
  if (size > kMaxStringBytes)
    return FormatError(fmt::format("{}: declares a {}-byte string, more than the limit of {}", where, size,
                                   kMaxStringBytes));
  Handle mem(H5Tcopy(ftype), H5Tclose);
  std::string buffer(size, '\0');
  const herr_t rc = is_attribute ? H5Aread(obj, mem.get(), buffer.data())
                                 : H5Dread(obj, mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data());
  if (rc < 0) return FormatError(where + ": cannot read the string (truncated file?)");
  while (!buffer.empty() && (buffer.back() == '\0' || buffer.back() == ' ')) buffer.pop_back();
  const size_t nul = buffer.find('\0');
  if (nul != std::string::npos) buffer.resize(nul);
  return buffer;
}

}  // namespace

Result<File> File::OpenReadOnly(const std::string& path) {
  SilenceErrors();
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path + ": file not found");
  if (fs::is_directory(path, ec)) return FormatError(path + ": is a folder, not an HDF5 file");
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  if (fs::file_size(path, ec) == 0) return FormatError(path + ": file is empty");
  if (H5Fis_hdf5(path.c_str()) <= 0) return FormatError(path + ": not an HDF5 file");
  UMBRA_RETURN_IF_ERROR(CheckHeadersInChild(path));
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.valid()) return FormatError(path + ": cannot open the HDF5 file (truncated or damaged)");
  return File(path, std::move(f));
}

Result<File> File::Create(const std::string& path) {
  SilenceErrors();
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // The 1.8 file format (readable by every HDF5 since 2008, h5py included) for its dense attribute storage:
  // attributes beyond 64 KiB (Umbra's metadata on the root group, docs/formats.md).
  if (!fapl.valid() || H5Pset_fapl_core(fapl.get(), size_t{1} << 20, /*backing_store=*/0) < 0 ||
      H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0)
    return InternalError(path + ": cannot set up HDF5's in-memory driver");
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!f.valid()) return IoError(path + ": cannot create the HDF5 file");
  File file(path, std::move(f));
  file.in_memory_ = true;
  return file;
}

File::~File() {
  if (in_memory_ && file_.valid()) (void)Close();
}

namespace {

Status WriteAllBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return IoError(fmt::format("{}: cannot create: {}", path, std::strerror(errno)));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      return IoError(fmt::format("{}: write failed after {} of {} bytes: {}", path, done, bytes.size(),
                                 std::strerror(err)));
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) return IoError(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
  return Status::Ok();
}

// Bob Jenkins' lookup3 hashlittle(), HDF5's metadata checksum (HDF5 file format spec, "Checksums").
std::uint32_t Lookup3(const unsigned char* k, size_t length) {
  auto rot = [](std::uint32_t x, int r) { return (x << r) | (x >> (32 - r)); };
  auto word = [](const unsigned char* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
           std::uint32_t(p[3]) << 24;
  };
  std::uint32_t a, b, c;
  a = b = c = 0xdeadbeef + static_cast<std::uint32_t>(length);
  for (; length > 12; length -= 12, k += 12) {
    a += word(k), b += word(k + 4), c += word(k + 8);
    a -= c, a ^= rot(c, 4), c += b;
    b -= a, b ^= rot(a, 6), a += c;
    c -= b, c ^= rot(b, 8), b += a;
    a -= c, a ^= rot(c, 16), c += b;
    b -= a, b ^= rot(a, 19), a += c;
    c -= b, c ^= rot(b, 4), b += a;
  }
  if (length == 0) return c;
  unsigned char tail[12] = {};
  std::memcpy(tail, k, length);
  a += word(tail), b += word(tail + 4), c += word(tail + 8);
  c ^= b, c -= rot(b, 14);
  a ^= c, a -= rot(c, 11);
  b ^= a, b -= rot(a, 25);
  c ^= b, c -= rot(b, 16);
  a ^= c, a -= rot(c, 4);
  b ^= a, b -= rot(a, 14);
  c ^= b, c -= rot(b, 24);
  return c;
}

// HDF5 1.10's H5Fget_file_image clears the superblock's "open for writing" flag in the image of a version
// 2+ superblock (the 1.8 format) but keeps the checksum of the flagged one, so the image would not open:
// the checksum is recomputed here (superblock v2: 12 bytes, four addresses, then the checksum).
void FixSuperblockChecksum(std::vector<unsigned char>& image) {
  if (image.size() < 12 || image[8] < 2) return;
  const size_t at = 12 + 4 * static_cast<size_t>(image[9]);
  if (image.size() < at + 4) return;
  const std::uint32_t sum = Lookup3(image.data(), at);
  for (int i = 0; i < 4; ++i) image[at + i] = static_cast<unsigned char>(sum >> (8 * i));
}

}  // namespace

Status File::Close() {
  if (!file_.valid()) return Status::Ok();
  if (!in_memory_) {
    file_.reset();
    return Status::Ok();
  }
  std::vector<unsigned char> image;
  const bool flushed = H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) >= 0;
  const ssize_t size = flushed ? H5Fget_file_image(file_.get(), nullptr, 0) : -1;
  if (size > 0) {
    image.resize(static_cast<size_t>(size));
    if (H5Fget_file_image(file_.get(), image.data(), image.size()) != size) image.clear();
    FixSuperblockChecksum(image);
  }
  file_.reset();
  if (image.empty()) return InternalError(path_ + ": HDF5 could not produce the file's contents");
  return WriteAllBytes(path_, image);
}

Status File::Error(const std::string& name, const std::string& problem) const {
  return FormatError(fmt::format("{}: dataset '{}': {}", path_, name, problem));
}

bool File::Has(const std::string& name) const {
  std::string cur;
  for (const std::string& part : SplitPath(name)) {
    cur += "/" + part;
    if (H5Lexists(id(), cur.c_str(), H5P_DEFAULT) <= 0) return false;
    if (H5Oexists_by_name(id(), cur.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return !cur.empty();
}

namespace {
H5O_type_t ObjectType(hid_t file, const std::string& name) {
  H5O_info_t info;
  if (H5Oget_info_by_name(file, name.c_str(), &info, H5P_DEFAULT) < 0) return H5O_TYPE_UNKNOWN;
  return info.type;
}
}  // namespace

bool File::IsGroup(const std::string& name) const {
  return (name == "/" || Has(name)) && ObjectType(id(), name) == H5O_TYPE_GROUP;
}
bool File::IsDataset(const std::string& name) const {
  return Has(name) && ObjectType(id(), name) == H5O_TYPE_DATASET;
}

Result<std::vector<std::string>> File::List(const std::string& group) const {
  if (!IsGroup(group)) return Error(group, "no such group");
  Handle g(H5Gopen2(id(), group.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) return Error(group, "cannot open the group");
  H5G_info_t info;
  if (H5Gget_info(g.get(), &info) < 0) return Error(group, "cannot read the group");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len =
        H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) return Error(group, "cannot read a member name");
    std::string n(static_cast<size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, n.data(), n.size(), H5P_DEFAULT);
    n.resize(static_cast<size_t>(len));
    names.push_back(n);
  }
  return names;
}

Result<Handle> File::OpenDataset(const std::string& name) const {
  if (!Has(name)) return NotFoundError(fmt::format("{}: dataset '{}' is missing", path_, name));
  if (ObjectType(id(), name) != H5O_TYPE_DATASET) return Error(name, "is a group, expected a dataset");
  Handle d(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) return Error(name, "cannot open (damaged file?)");
  return d;
}

Result<DatasetInfo> File::Info(const std::string& name) const {
  UMBRA_ASSIGN_OR_RETURN(Handle d, OpenDataset(name));
  Handle space(H5Dget_space(d.get()), H5Sclose);
  Handle type(H5Dget_type(d.get()), H5Tclose);
  if (!space.valid() || !type.valid()) return Error(name, "cannot read its shape or type");
  DatasetInfo info;
  info.type_class = H5Tget_class(type.get());
  const H5S_class_t sc = H5Sget_simple_extent_type(space.get());
  if (sc == H5S_NULL) {
    info.is_null = true;
    return info;
  }
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) return Error(name, "cannot read its shape");
  info.shape.resize(rank);
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), info.shape.data(), nullptr);
  return info;
}

Status File::ReadRaw(const std::string& name, hid_t mem_type, void* buffer, size_t) const {
  UMBRA_ASSIGN_OR_RETURN(Handle d, OpenDataset(name));
  if (H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer) < 0)
    return Error(name, "cannot read the data (truncated file or unconvertible type)");
  return Status::Ok();
}

// Refuses a dataset whose declared size the file cannot hold: more elements than kMaxDatasetElements, more
// bytes than are stored (uncompressed), or more than kMaxCompressionRatio times them (compressed).
Status File::CheckDeclaredSize(const std::string& name, const DatasetInfo& info) const {
  std::uint64_t n = 1;
  for (hsize_t d : info.shape) {
    if (d != 0 && n > kMaxDatasetElements / d)
      return Error(
          name, fmt::format("declares more than {} elements; refusing to allocate it", kMaxDatasetElements));
    n *= d;
  }
  if (info.is_null || n == 0) return Status::Ok();
  if (n > kMaxDatasetElements)
    return Error(name,
                 fmt::format("declares {} elements, more than the limit of {}", n, kMaxDatasetElements));
  UMBRA_ASSIGN_OR_RETURN(Handle d, OpenDataset(name));
  Handle type(H5Dget_type(d.get()), H5Tclose);
  Handle plist(H5Dget_create_plist(d.get()), H5Pclose);
  if (!type.valid() || !plist.valid()) return Error(name, "cannot read its type or layout");
  const std::uint64_t declared = n * H5Tget_size(type.get());
  const std::uint64_t stored = H5Dget_storage_size(d.get());
  const bool filtered = H5Pget_nfilters(plist.get()) > 0;
  if (!filtered && stored < declared)
    return Error(name, fmt::format("declares {} bytes but the file stores {} (truncated or damaged)",
                                   declared, stored));
  if (filtered && stored * kMaxCompressionRatio < declared)
    return Error(name, fmt::format("declares {} bytes from {} compressed bytes, more than {}:1 (a "
                                   "decompression bomb or a damaged file)",
                                   declared, stored, kMaxCompressionRatio));
  return Status::Ok();
}

template <typename T>
Result<std::vector<T>> File::Read(const std::string& name, std::vector<hsize_t>* shape) const {
  UMBRA_ASSIGN_OR_RETURN(DatasetInfo info, Info(name));
  if (shape) *shape = info.shape;
  UMBRA_RETURN_IF_ERROR(CheckDeclaredSize(name, info));
  const size_t n = info.num_elements();
  if (info.is_null || n == 0) return std::vector<T>();
  if (info.type_class == H5T_ENUM) {
    UMBRA_ASSIGN_OR_RETURN(Handle d, OpenDataset(name));
    Handle ftype(H5Dget_type(d.get()), H5Tclose);
    Handle mem(H5Tget_native_type(ftype.get(), H5T_DIR_ASCEND), H5Tclose);
    Handle base(H5Tget_super(ftype.get()), H5Tclose);
    const size_t size = H5Tget_size(mem.get());
    std::vector<unsigned char> bytes(n * size);
    if (H5Dread(d.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0)
      return Error(name, "cannot read the enum values");
    const std::vector<double> values =
        IntegersFromBytes(bytes, n, size, H5Tget_sign(base.get()) == H5T_SGN_2);
    return std::vector<T>(values.begin(), values.end());
  }
  if (info.type_class != H5T_INTEGER && info.type_class != H5T_FLOAT)
    return Error(name, fmt::format("expected numbers, got a {} dataset", ClassName(info.type_class)));
  std::vector<T> out(n);
  UMBRA_RETURN_IF_ERROR(ReadRaw(name, NativeType<T>(), out.data(), n));
  return out;
}

template Result<std::vector<double>> File::Read(const std::string&, std::vector<hsize_t>*) const;
template Result<std::vector<float>> File::Read(const std::string&, std::vector<hsize_t>*) const;
template Result<std::vector<std::int32_t>> File::Read(const std::string&, std::vector<hsize_t>*) const;
template Result<std::vector<std::uint32_t>> File::Read(const std::string&, std::vector<hsize_t>*) const;
template Result<std::vector<std::uint16_t>> File::Read(const std::string&, std::vector<hsize_t>*) const;
template Result<std::vector<std::uint8_t>> File::Read(const std::string&, std::vector<hsize_t>*) const;
template Result<std::vector<std::int64_t>> File::Read(const std::string&, std::vector<hsize_t>*) const;

Result<double> File::ReadScalar(const std::string& name) const {
  UMBRA_ASSIGN_OR_RETURN(DatasetInfo info, Info(name));
  if (info.is_null) return Error(name, "is empty, expected one number");
  if (info.num_elements() != 1)
    return Error(name, fmt::format("expected one number, got {} values", info.num_elements()));
  UMBRA_ASSIGN_OR_RETURN(std::vector<double> v, Read<double>(name));
  return v[0];
}

Result<std::string> File::ReadString(const std::string& name) const {
  UMBRA_ASSIGN_OR_RETURN(Handle d, OpenDataset(name));
  Handle type(H5Dget_type(d.get()), H5Tclose);
  Handle space(H5Dget_space(d.get()), H5Sclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    return Error(name,
                 fmt::format("expected a string, got a {} dataset", ClassName(H5Tget_class(type.get()))));
  if (H5Tis_variable_str(type.get()) > 0 && H5Sget_simple_extent_npoints(space.get()) == 1) {
    UMBRA_ASSIGN_OR_RETURN(
        std::optional<std::string> text,
        ReadVariableString(path_, id(), d.get(), fmt::format("{}: dataset '{}'", path_, name)));
    if (text) return *text;
  }
  return ReadStringFrom(d.get(), type.get(), space.get(), false,
                        fmt::format("{}: dataset '{}'", path_, name));
}

Result<std::string> File::ReadStringAttribute(const std::string& object, const std::string& attribute) const {
  const std::string where = fmt::format("{}: attribute '{}' of '{}'", path_, attribute, object);
  if (object != "/" && !Has(object)) return NotFoundError(where + " is missing");
  if (H5Aexists_by_name(id(), object.c_str(), attribute.c_str(), H5P_DEFAULT) <= 0)
    return NotFoundError(where + " is missing");
  Handle a(H5Aopen_by_name(id(), object.c_str(), attribute.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) return FormatError(where + ": cannot open");
  Handle type(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return FormatError(where + ": not a string");
  return ReadStringFrom(a.get(), type.get(), space.get(), true, where);
}

Status File::EnsureParentGroups(const std::string& name) {
  const std::vector<std::string> parts = SplitPath(name);
  std::string cur;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    cur += "/" + parts[i];
    if (H5Lexists(id(), cur.c_str(), H5P_DEFAULT) > 0) continue;
    Handle g(H5Gcreate2(id(), cur.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.valid()) return IoError(fmt::format("{}: cannot create group '{}'", path_, cur));
  }
  return Status::Ok();
}

Result<Handle> File::CreateDataset(const std::string& name, hid_t type, const std::vector<hsize_t>& shape,
                                   hid_t dcpl) {
  UMBRA_RETURN_IF_ERROR(EnsureParentGroups(name));
  Handle space(shape.empty() ? H5Screate(H5S_SCALAR)
                             : H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr),
               H5Sclose);
  if (!space.valid()) return IoError(fmt::format("{}: dataset '{}': bad shape", path_, name));
  Handle d(H5Dcreate2(id(), name.c_str(), type, space.get(), H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (!d.valid()) return IoError(fmt::format("{}: cannot create dataset '{}'", path_, name));
  return d;
}

namespace {

// Chunks of whole trailing dimensions, the leading ones halved until a chunk is at most 1 MiB: a time-first
// H is chunked along time, each chunk every measurement over a run of bins.
std::vector<hsize_t> ChunkShape(const std::vector<hsize_t>& shape, size_t element_size) {
  constexpr hsize_t kMaxChunkBytes = hsize_t{1} << 20;
  std::vector<hsize_t> chunk = shape;
  auto bytes = [&] {
    hsize_t b = element_size;
    for (hsize_t c : chunk) b *= c;
    return b;
  };
  for (size_t i = 0; i < chunk.size() && bytes() > kMaxChunkBytes; ++i)
    while (chunk[i] > 1 && bytes() > kMaxChunkBytes) chunk[i] = (chunk[i] + 1) / 2;
  return chunk;
}

}  // namespace

template <typename T>
Status File::WriteCompressed(const std::string& name, const std::vector<hsize_t>& shape, const T* data) {
  size_t n = 1;
  for (hsize_t s : shape) n *= s;
  if (shape.empty() || n == 0 || H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) return Write(name, shape, data);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  const std::vector<hsize_t> chunk = ChunkShape(shape, sizeof(T));
  if (!dcpl.valid() || H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 ||
      H5Pset_shuffle(dcpl.get()) < 0 || H5Pset_deflate(dcpl.get(), kDeflateLevel) < 0)
    return InternalError(fmt::format("{}: dataset '{}': cannot set up compression", path_, name));
  UMBRA_ASSIGN_OR_RETURN(Handle d, CreateDataset(name, NativeType<T>(), shape, dcpl.get()));
  if (H5Dwrite(d.get(), NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    return IoError(fmt::format("{}: cannot write dataset '{}' (disk full?)", path_, name));
  return Status::Ok();
}

template Status File::WriteCompressed(const std::string&, const std::vector<hsize_t>&, const float*);
template Status File::WriteCompressed(const std::string&, const std::vector<hsize_t>&, const std::uint32_t*);

bool File::HasAttribute(const std::string& object, const std::string& attribute) const {
  if (object != "/" && !Has(object)) return false;
  return H5Aexists_by_name(id(), object.c_str(), attribute.c_str(), H5P_DEFAULT) > 0;
}

template <typename T>
Status File::WriteAttribute(const std::string& object, const std::string& attribute,
                            const std::vector<hsize_t>& shape, const std::vector<T>& values) {
  Handle space(shape.empty() ? H5Screate(H5S_SCALAR)
                             : H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr),
               H5Sclose);
  Handle a(H5Acreate_by_name(id(), object.c_str(), attribute.c_str(), NativeType<T>(), space.get(),
                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!space.valid() || !a.valid() ||
      (!values.empty() && H5Awrite(a.get(), NativeType<T>(), values.data()) < 0))
    return IoError(fmt::format("{}: cannot write attribute '{}' of '{}'", path_, attribute, object));
  return Status::Ok();
}

template Status File::WriteAttribute(const std::string&, const std::string&, const std::vector<hsize_t>&,
                                     const std::vector<double>&);
template Status File::WriteAttribute(const std::string&, const std::string&, const std::vector<hsize_t>&,
                                     const std::vector<std::int32_t>&);
template Status File::WriteAttribute(const std::string&, const std::string&, const std::vector<hsize_t>&,
                                     const std::vector<std::uint32_t>&);

// As Read, for an attribute: numbers only, at most kMaxDatasetElements, and exactly the bytes its type and
// shape declare stored (attributes are never compressed).
template <typename T>
Result<std::vector<T>> File::ReadAttribute(const std::string& object, const std::string& attribute,
                                           std::vector<hsize_t>* shape, bool integers) const {
  const std::string where = fmt::format("{}: attribute '{}' of '{}'", path_, attribute, object);
  if (!HasAttribute(object, attribute)) return NotFoundError(where + " is missing");
  Handle a(H5Aopen_by_name(id(), object.c_str(), attribute.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) return FormatError(where + ": cannot open");
  Handle type(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if (!type.valid() || !space.valid()) return FormatError(where + ": cannot read its shape or type");
  const H5T_class_t tc = H5Tget_class(type.get());
  if (tc != H5T_INTEGER && (integers || tc != H5T_FLOAT))
    return FormatError(fmt::format("{}: expected {}, got a {} attribute", where,
                                   integers ? "integers" : "numbers", ClassName(tc)));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) return FormatError(where + ": cannot read its shape");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  std::uint64_t n = H5Sget_simple_extent_type(space.get()) == H5S_NULL ? 0 : 1;
  for (hsize_t d : dims) {
    if (d != 0 && n > kMaxDatasetElements / d)
      return FormatError(fmt::format("{}: declares more than {} elements", where, kMaxDatasetElements));
    n *= d;
  }
  if (n * H5Tget_size(type.get()) != H5Aget_storage_size(a.get()))
    return FormatError(where + ": its stored size does not match its shape (damaged)");
  if (shape) *shape = dims;
  std::vector<T> out(static_cast<size_t>(n));
  if (n > 0 && H5Aread(a.get(), NativeType<T>(), out.data()) < 0)
    return FormatError(where + ": cannot read the numbers");
  return out;
}

template Result<std::vector<double>> File::ReadAttribute(const std::string&, const std::string&,
                                                         std::vector<hsize_t>*, bool) const;
template Result<std::vector<std::int32_t>> File::ReadAttribute(const std::string&, const std::string&,
                                                               std::vector<hsize_t>*, bool) const;
template Result<std::vector<std::int64_t>> File::ReadAttribute(const std::string&, const std::string&,
                                                               std::vector<hsize_t>*, bool) const;

template <typename T>
Status File::Write(const std::string& name, const std::vector<hsize_t>& shape, const T* data) {
  UMBRA_ASSIGN_OR_RETURN(Handle d, CreateDataset(name, NativeType<T>(), shape));
  size_t n = 1;
  for (hsize_t s : shape) n *= s;
  if (n > 0 && H5Dwrite(d.get(), NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    return IoError(fmt::format("{}: cannot write dataset '{}' (disk full?)", path_, name));
  return Status::Ok();
}

template Status File::Write(const std::string&, const std::vector<hsize_t>&, const double*);
template Status File::Write(const std::string&, const std::vector<hsize_t>&, const float*);
template Status File::Write(const std::string&, const std::vector<hsize_t>&, const std::int32_t*);
template Status File::Write(const std::string&, const std::vector<hsize_t>&, const std::uint32_t*);
template Status File::Write(const std::string&, const std::vector<hsize_t>&, const std::uint16_t*);
template Status File::Write(const std::string&, const std::vector<hsize_t>&, const std::uint8_t*);
template Status File::Write(const std::string&, const std::vector<hsize_t>&, const std::int8_t*);
template Status File::Write(const std::string&, const std::vector<hsize_t>&, const std::int64_t*);

Status File::WriteScalar(const std::string& name, double value) { return Write(name, {}, &value); }

Status File::WriteString(const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  UMBRA_ASSIGN_OR_RETURN(Handle d, CreateDataset(name, type.get(), {}));
  const char* text = value.c_str();
  if (H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text) < 0)
    return IoError(fmt::format("{}: cannot write dataset '{}'", path_, name));
  return Status::Ok();
}

Status File::WriteEnum(const std::string& name, const std::vector<std::pair<std::string, int>>& members,
                       int value) {
  Handle type(H5Tenum_create(H5T_NATIVE_INT32), H5Tclose);
  for (const auto& [member, v] : members) {
    const std::int32_t iv = v;
    H5Tenum_insert(type.get(), member.c_str(), &iv);
  }
  UMBRA_ASSIGN_OR_RETURN(Handle d, CreateDataset(name, type.get(), {1}));
  const std::int32_t iv = value;
  if (H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &iv) < 0)
    return IoError(fmt::format("{}: cannot write dataset '{}'", path_, name));
  return Status::Ok();
}

Status File::WriteBool(const std::string& name, bool value) {
  Handle type(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
  const std::int8_t f = 0, t = 1;
  H5Tenum_insert(type.get(), "FALSE", &f);
  H5Tenum_insert(type.get(), "TRUE", &t);
  UMBRA_ASSIGN_OR_RETURN(Handle d, CreateDataset(name, type.get(), {}));
  const std::int8_t v = value ? 1 : 0;
  if (H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
    return IoError(fmt::format("{}: cannot write dataset '{}'", path_, name));
  return Status::Ok();
}

Status File::WriteStringAttribute(const std::string& object, const std::string& attribute,
                                  const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<size_t>(1, value.size()));
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate_by_name(id(), object.c_str(), attribute.c_str(), type.get(), space.get(), H5P_DEFAULT,
                             H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.valid() || H5Awrite(a.get(), type.get(), value.c_str()) < 0)
    return IoError(fmt::format("{}: cannot write attribute '{}' of '{}'", path_, attribute, object));
  return Status::Ok();
}

}  // namespace umbra::h5
