#include "core/internal/mat_v5_layout.h"

#include <fmt/format.h>
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <string_view>

#include "core/internal/hdf5_file.h"

namespace umbra {

namespace {

// MAT-file data types (miINT8 = 1 ...) and their element sizes; 0 for the container types.
constexpr int kMiMatrix = 14;
constexpr int kMiCompressed = 15;
size_t ElementSize(std::uint32_t type) {
  switch (type) {
    case 1:   // miINT8
    case 2:   // miUINT8
    case 16:  // miUTF8
      return 1;
    case 3:   // miINT16
    case 4:   // miUINT16
    case 17:  // miUTF16
      return 2;
    case 5:   // miINT32
    case 6:   // miUINT32
    case 7:   // miSINGLE
    case 18:  // miUTF32
      return 4;
    case 9:   // miDOUBLE
    case 12:  // miINT64
    case 13:  // miUINT64
      return 8;
    default:
      return 0;
  }
}

// Array classes (mxCELL_CLASS = 1 ...).
constexpr int kMxCell = 1, kMxStruct = 2, kMxDouble = 6, kMxUint64 = 15;

struct Element {
  std::uint32_t type = 0;
  std::string_view data;
  size_t end = 0;  // offset after the element and its padding
};

class Reader {
 public:
  Reader(const std::string& path, bool swap) : path_(path), swap_(swap) {}

  std::uint32_t U32(std::string_view s, size_t at) const {
    std::uint32_t v;
    std::memcpy(&v, s.data() + at, 4);
    return swap_ ? __builtin_bswap32(v) : v;
  }

  // The element at `at` of `s`; `padded`: data padded to 8 bytes (every element but a top-level compressed
  // one, and a top-level miMATRIX whose size already includes it).
  Result<Element> Next(std::string_view s, size_t at, const std::string& where) const {
    if (at + 8 > s.size()) return Error(where, fmt::format("truncated in a tag at byte {}", at));
    Element e;
    const std::uint32_t first = U32(s, at);
    if (first >> 16) {  // small data element: size in the upper half, up to 4 bytes of data in the tag
      e.type = first & 0xFFFF;
      const size_t n = first >> 16;
      if (n > 4) return Error(where, fmt::format("small element of {} bytes at byte {}", n, at));
      e.data = s.substr(at + 4, n);
      e.end = at + 8;
      return e;
    }
    e.type = first;
    const std::uint64_t n = U32(s, at + 4);
    if (at + 8 + n > s.size())
      return Error(where, fmt::format("element at byte {} needs {} bytes, {} remain (truncated)", at, n,
                                      s.size() - at - 8));
    e.data = s.substr(at + 8, n);
    e.end = static_cast<size_t>(std::min<std::uint64_t>(s.size(), at + 8 + ((n + 7) / 8) * 8));
    return e;
  }

  // An miMATRIX's content: flags, dimensions, name, then per class the data or the nested arrays.
  Status CheckMatrix(std::string_view m, const std::string& where, int depth) const {
    if (depth > 16) return Error(where, "arrays nested more than 16 deep");
    if (m.empty()) return Status::Ok();  // an empty array
    UMBRA_ASSIGN_OR_RETURN(Element flags, Next(m, 0, where));
    if (flags.data.size() < 8) return Error(where, "array flags are truncated");
    const int cls = static_cast<int>(U32(flags.data, 0) & 0xFF);
    const bool complex = (U32(flags.data, 0) >> 11) & 1;
    UMBRA_ASSIGN_OR_RETURN(Element dims, Next(m, flags.end, where));
    if (dims.data.size() % 4 != 0 || dims.data.size() < 8) return Error(where, "bad dimensions");
    std::uint64_t count = 1;
    for (size_t i = 0; i < dims.data.size(); i += 4) {
      const std::int32_t d = static_cast<std::int32_t>(U32(dims.data, i));
      if (d < 0) return Error(where, fmt::format("negative dimension {}", d));
      if (d != 0 && count > h5::kMaxDatasetElements / static_cast<std::uint64_t>(d))
        return Error(where, fmt::format("declares more than {} elements", h5::kMaxDatasetElements));
      count *= static_cast<std::uint64_t>(d);
    }
    UMBRA_ASSIGN_OR_RETURN(Element name, Next(m, dims.end, where));
    const std::string inner = where + (name.data.empty() ? "" : " '" + std::string(name.data) + "'");
    size_t at = name.end;
    if (cls >= kMxDouble && cls <= kMxUint64) {
      for (int part = 0; part < (complex ? 2 : 1); ++part) {
        UMBRA_ASSIGN_OR_RETURN(Element data, Next(m, at, inner));
        const size_t size = ElementSize(data.type);
        if (size == 0) return Error(inner, fmt::format("data of unknown type {}", data.type));
        if (data.data.size() != count * size)
          return Error(inner, fmt::format("declares {} elements but holds {} bytes of {}-byte values", count,
                                          data.data.size(), size));
        at = data.end;
      }
      return Status::Ok();
    }
    if (cls == kMxStruct) {
      UMBRA_ASSIGN_OR_RETURN(Element name_length, Next(m, at, inner));
      UMBRA_ASSIGN_OR_RETURN(Element names, Next(m, name_length.end, inner));
      const std::uint32_t len = name_length.data.size() >= 4 ? U32(name_length.data, 0) : 0;
      const std::uint64_t fields = len > 0 ? names.data.size() / len : 0;
      at = names.end;
      for (std::uint64_t k = 0; k < count * fields && at < m.size(); ++k) {
        UMBRA_ASSIGN_OR_RETURN(Element field, Next(m, at, inner));
        if (field.type != kMiMatrix) return Error(inner, "a struct field is not an array");
        std::string field_name(names.data.substr(static_cast<size_t>(k % fields) * len, len));
        field_name.resize(std::min(field_name.size(), field_name.find('\0')));
        UMBRA_RETURN_IF_ERROR(CheckMatrix(field.data, inner + "." + field_name, depth + 1));
        at = field.end;
      }
      return Status::Ok();
    }
    if (cls == kMxCell) {
      for (std::uint64_t k = 0; k < count && at < m.size(); ++k) {
        UMBRA_ASSIGN_OR_RETURN(Element cell, Next(m, at, inner));
        if (cell.type != kMiMatrix) return Error(inner, "a cell is not an array");
        UMBRA_RETURN_IF_ERROR(CheckMatrix(cell.data, inner + "{}", depth + 1));
        at = cell.end;
      }
    }
    return Status::Ok();  // char, sparse, objects: libmatio checks what it reads
  }

  // Inflates a compressed element, refusing one that declares more than the maximum ratio or ends early.
  Result<std::string> Inflate(std::string_view compressed, const std::string& where) const {
    z_stream z{};
    if (inflateInit(&z) != Z_OK) return InternalError("zlib: cannot initialise");
    std::string out;
    std::uint64_t expected = 0;  // known once the inner tag is out
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
    z.avail_in = static_cast<uInt>(compressed.size());
    char buffer[1 << 16];
    int rc = Z_OK;
    while (rc == Z_OK) {
      z.next_out = reinterpret_cast<Bytef*>(buffer);
      z.avail_out = sizeof(buffer);
      rc = inflate(&z, Z_NO_FLUSH);
      if (rc != Z_OK && rc != Z_STREAM_END) break;
      out.append(buffer, sizeof(buffer) - z.avail_out);
      if (expected == 0 && out.size() >= 8) {
        expected = 8 + static_cast<std::uint64_t>(U32(out, 4));
        if (expected > compressed.size() * h5::kMaxCompressionRatio + 64) {
          inflateEnd(&z);
          return Error(where,
                       fmt::format("compressed element of {} bytes declares {} bytes, more than {}:1 (a "
                                   "decompression bomb or a damaged file)",
                                   compressed.size(), expected, h5::kMaxCompressionRatio));
        }
      }
      if (expected > 0 && out.size() > expected) break;
    }
    inflateEnd(&z);
    if (expected == 0 || out.size() < expected)
      return Error(where, fmt::format("compressed stream is cut short: {} of {} bytes", out.size(),
                                      expected == 0 ? 8 : expected));
    out.resize(static_cast<size_t>(expected));
    return out;
  }

  Status Error(const std::string& where, const std::string& problem) const {
    return FormatError(fmt::format("{}: {}: {}", path_, where, problem));
  }

 private:
  const std::string& path_;
  bool swap_;
};

}  // namespace

Status CheckMatV5Layout(const std::string& path, const std::string& bytes) {
  if (bytes.size() < 128) return FormatError(path + ": file is truncated (shorter than a MATLAB v5 header)");
  const bool swap = bytes[126] == 'M' && bytes[127] == 'I';
  if (!swap && !(bytes[126] == 'I' && bytes[127] == 'M'))
    return FormatError(path + ": not a MATLAB v5 .mat file (bad endian indicator)");
  const Reader reader(path, swap);
  const std::string_view file(bytes);
  size_t at = 128;
  for (int index = 0; at < file.size(); ++index) {
    const std::string where = fmt::format("element {}", index);
    UMBRA_ASSIGN_OR_RETURN(Element e, reader.Next(file, at, where));
    // A top-level miMATRIX's size includes its padding; miCOMPRESSED is not padded.
    at = e.type == kMiCompressed ? static_cast<size_t>(e.data.data() - file.data()) + e.data.size() : e.end;
    if (e.type == kMiMatrix) {
      UMBRA_RETURN_IF_ERROR(reader.CheckMatrix(e.data, where, 0));
    } else if (e.type == kMiCompressed) {
      UMBRA_ASSIGN_OR_RETURN(const std::string inflated, reader.Inflate(e.data, where));
      UMBRA_ASSIGN_OR_RETURN(Element inner, reader.Next(inflated, 0, where));
      if (inner.type == kMiMatrix) UMBRA_RETURN_IF_ERROR(reader.CheckMatrix(inner.data, where, 0));
    }
  }
  return Status::Ok();
}

}  // namespace umbra
