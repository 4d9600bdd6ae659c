// A small RAII layer over the HDF5 C API: handles always close, every error names the file and the
// dataset, and HDF5's own error-stack printing is switched off so only Umbra's message reaches the user.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace umbra::h5 {

// Turns off HDF5's automatic error printing (idempotent; done by every File constructor).
void SilenceErrors();

// An owned hid_t closed with the matching H5*close on destruction.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = H5I_INVALID_HID;
  }
  // Gives up ownership without closing.
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Element types the wrapper reads and writes.
template <typename T>
hid_t NativeType();

// The most elements one dataset may hold (4 GiB of float32): a bound on the memory a file can make a
// reader allocate, whatever its header declares.
inline constexpr std::uint64_t kMaxDatasetElements = std::uint64_t{1} << 30;
// A compressed dataset may declare at most this many bytes per stored byte (deflate tops out near 1032:1);
// more is a decompression bomb.
inline constexpr std::uint64_t kMaxCompressionRatio = 1100;
// WriteCompressed's deflate level (1-9): docs/formats.md compares the sizes and read times.
inline constexpr int kDeflateLevel = 4;

// What a dataset holds, without reading it.
struct DatasetInfo {
  std::vector<hsize_t> shape;  // empty for a scalar
  H5T_class_t type_class = H5T_NO_CLASS;
  bool is_null = false;  // an empty (H5S_NULL) dataset, h5py's Empty
  size_t num_elements() const {
    size_t n = 1;
    for (hsize_t d : shape) n *= d;
    return is_null ? 0 : n;
  }
};

class File {
 public:
  // Opens an existing file read-only; errors when it is missing, empty, truncated or not HDF5.
  static Result<File> OpenReadOnly(const std::string& path);
  // Creates a file for writing. It is built in memory (HDF5's core driver) and reaches the disk in Close():
  // HDF5 itself never meets a full disk or a write error, which it does not survive (a failed H5Fclose
  // leaves a file that crashes the library at exit).
  static Result<File> Create(const std::string& path);
  // Writes a created file to its path (truncating it) with every write error reported; for a file opened
  // read-only it just closes. A created file that is never closed is written by the destructor, unchecked.
  Status Close();

  ~File();
  File(File&&) noexcept = default;
  File& operator=(File&&) noexcept = default;

  const std::string& path() const { return path_; }
  hid_t id() const { return file_.get(); }

  // True when the link `name` (may contain '/') exists.
  bool Has(const std::string& name) const;
  bool IsGroup(const std::string& name) const;
  bool IsDataset(const std::string& name) const;
  // Names of the members of a group ("/" for the root).
  Result<std::vector<std::string>> List(const std::string& group) const;
  Result<DatasetInfo> Info(const std::string& name) const;

  // Reads a numeric dataset (integer, float or enum class) converted to T; `shape` gets its dimensions.
  template <typename T>
  Result<std::vector<T>> Read(const std::string& name, std::vector<hsize_t>* shape = nullptr) const;
  // A dataset holding exactly one number (scalar or any shape of one element); enums and h5py booleans
  // give their integer value.
  Result<double> ReadScalar(const std::string& name) const;
  // A string dataset (fixed or variable length, scalar or one element).
  Result<std::string> ReadString(const std::string& name) const;
  // A string attribute of an object, or NotFound.
  Result<std::string> ReadStringAttribute(const std::string& object, const std::string& attribute) const;

  // Writers; intermediate groups are created.
  template <typename T>
  Status Write(const std::string& name, const std::vector<hsize_t>& shape, const T* data);
  template <typename T>
  Status Write(const std::string& name, const std::vector<hsize_t>& shape, const std::vector<T>& data) {
    return Write(name, shape, data.data());
  }
  // Chunked, byte-shuffled and deflated (docs/formats.md: sizes and read times); uncompressed where HDF5
  // lacks deflate.
  template <typename T>
  Status WriteCompressed(const std::string& name, const std::vector<hsize_t>& shape, const T* data);
  template <typename T>
  Status WriteCompressed(const std::string& name, const std::vector<hsize_t>& shape,
                         const std::vector<T>& data) {
    return WriteCompressed(name, shape, data.data());
  }
  Status WriteScalar(const std::string& name, double value);
  // A variable-length UTF-8 string scalar, as h5py writes a Python str.
  Status WriteString(const std::string& name, const std::string& value);
  // An enum with an int32 base and the given members, shape (1,), as tal writes its enums.
  Status WriteEnum(const std::string& name, const std::vector<std::pair<std::string, int>>& members,
                   int value);
  // h5py's boolean: an int8 enum {FALSE=0, TRUE=1}, scalar.
  Status WriteBool(const std::string& name, bool value);
  Status WriteStringAttribute(const std::string& object, const std::string& attribute,
                              const std::string& value);
  // A numeric attribute of `shape` (empty: scalar) on `object` ("/" for the root group).
  template <typename T>
  Status WriteAttribute(const std::string& object, const std::string& attribute,
                        const std::vector<hsize_t>& shape, const std::vector<T>& values);
  bool HasAttribute(const std::string& object, const std::string& attribute) const;
  // A numeric attribute converted to T, with the size checks of Read; `shape` gets its dimensions.
  // `integers`: refuse anything but an integer type (counts, indices).
  template <typename T>
  Result<std::vector<T>> ReadAttribute(const std::string& object, const std::string& attribute,
                                       std::vector<hsize_t>* shape = nullptr, bool integers = false) const;

  // "FILE: dataset 'NAME': PROBLEM".
  Status Error(const std::string& name, const std::string& problem) const;

 private:
  File(std::string path, Handle file) : path_(std::move(path)), file_(std::move(file)) {}
  Result<Handle> OpenDataset(const std::string& name) const;
  Status EnsureParentGroups(const std::string& name);
  Result<Handle> CreateDataset(const std::string& name, hid_t type, const std::vector<hsize_t>& shape,
                               hid_t dcpl = H5P_DEFAULT);
  Status CheckDeclaredSize(const std::string& name, const DatasetInfo& info) const;
  Status ReadRaw(const std::string& name, hid_t mem_type, void* buffer, size_t expected_elements) const;

  std::string path_;
  Handle file_;
  bool in_memory_ = false;  // created: Close() writes the image to path_
};

}  // namespace umbra::h5
