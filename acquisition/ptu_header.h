// PicoQuant's tagged file header (PTU photon streams, PHU histograms): an 8-byte magic, an 8-byte version,
// then tags of 48 bytes {ident[32], index int32, type uint32, value int64}, variable-length tags followed by
// their payload, up to the `Header_End` tag. Source: PicoQuant "Time-Tagged File Format Demos"
// (doc/apx_tagtypes.html, PTU/C/ptudemo.cc). Little-endian throughout.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::acquisition {

enum class TagType : std::uint32_t {
  kEmpty8 = 0xFFFF0008,
  kBool8 = 0x00000008,
  kInt8 = 0x10000008,
  kBitSet64 = 0x11000008,
  kColor8 = 0x12000008,
  kFloat8 = 0x20000008,
  kTDateTime = 0x21000008,  // days since 1899-12-30 (Delphi TDateTime), a double
  kFloat8Array = 0x2001FFFF,
  kAnsiString = 0x4001FFFF,
  kWideString = 0x4002FFFF,  // UTF-16LE in the file, UTF-8 here
  kBinaryBlob = 0xFFFFFFFF,
};

const char* TagTypeName(TagType type);
bool IsKnownTagType(std::uint32_t type);

struct Tag {
  std::string ident;  // at most 31 bytes
  std::int32_t index = -1;
  TagType type = TagType::kEmpty8;
  std::int64_t int_value = 0;      // Empty8 (raw value), Bool8 (0 / nonzero), Int8, BitSet64, Color8
  double float_value = 0.0;        // Float8, TDateTime
  std::vector<double> floats;      // Float8Array
  std::string text;                // AnsiString (bytes as stored, trailing NULs removed), WideString (UTF-8)
  std::vector<std::uint8_t> blob;  // BinaryBlob
  std::uint64_t offset = 0;        // byte offset of the tag in the file (read only)

  static Tag Empty(std::string ident, std::int32_t index = -1);
  static Tag Bool(std::string ident, bool value, std::int32_t index = -1);
  static Tag Int(std::string ident, std::int64_t value, std::int32_t index = -1);
  static Tag BitSet(std::string ident, std::uint64_t value, std::int32_t index = -1);
  static Tag Color(std::string ident, std::uint64_t value, std::int32_t index = -1);
  static Tag Float(std::string ident, double value, std::int32_t index = -1);
  static Tag DateTime(std::string ident, double days_since_1899, std::int32_t index = -1);
  static Tag FloatArray(std::string ident, std::vector<double> values, std::int32_t index = -1);
  static Tag AnsiString(std::string ident, std::string value, std::int32_t index = -1);
  static Tag WideString(std::string ident, std::string utf8, std::int32_t index = -1);
  static Tag Blob(std::string ident, std::vector<std::uint8_t> bytes, std::int32_t index = -1);

  // The tag as "Ident(index)".
  std::string name() const;
  bool operator==(const Tag& o) const;
};

// Delphi TDateTime <-> seconds since the Unix epoch.
double TDateTimeToUnixSeconds(double days);
double UnixSecondsToTDateTime(double seconds);

inline constexpr const char* kPtuMagic = "PQTTTR";
inline constexpr const char* kPhuMagic = "PQHISTO";
inline constexpr const char* kHeaderEnd = "Header_End";

struct TaggedHeader {
  std::string magic = kPtuMagic;  // "PQTTTR" or "PQHISTO"
  std::string version = "1.0.00";
  std::vector<Tag> tags;          // without Header_End
  std::uint64_t data_offset = 0;  // read: first byte after Header_End

  const Tag* Find(const std::string& ident, std::int32_t index = -1) const;
  // Typed look-ups; a missing tag or a tag of another type is a FieldError naming `file`.
  Result<std::int64_t> GetInt(const std::string& file, const std::string& ident,
                              std::int32_t index = -1) const;
  Result<double> GetFloat(const std::string& file, const std::string& ident, std::int32_t index = -1) const;
  // Adds the tag, or replaces the one with the same ident and index.
  void Set(Tag tag);
};

// Random access to the bytes of a file or a buffer, so the header parser can check every length against
// what is really there before it allocates.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::uint64_t size() const = 0;
  // Reads exactly `n` bytes at `offset` into `out`.
  virtual Status Read(std::uint64_t offset, size_t n, void* out) const = 0;
};

// A ByteSource over memory (the fuzzers, tests).
class MemoryByteSource : public ByteSource {
 public:
  MemoryByteSource(const void* data, size_t size)
      : data_(static_cast<const std::uint8_t*>(data)), size_(size) {}
  std::uint64_t size() const override { return size_; }
  Status Read(std::uint64_t offset, size_t n, void* out) const override;

 private:
  const std::uint8_t* data_;
  size_t size_;
};

// Limits that keep a corrupt header from allocating without bound.
struct HeaderLimits {
  std::uint64_t max_tag_payload_bytes = 64ull << 20;  // one string, array or blob
  std::uint64_t max_header_bytes = 256ull << 20;      // all tags together
  size_t max_tags = 1 << 20;
  Status Validate() const;
};

// Parses the tagged header. Errors read "FILE: byte OFFSET: PROBLEM".
Result<TaggedHeader> ParseTaggedHeader(const ByteSource& source, const std::string& file,
                                       const HeaderLimits& limits = {});
// The bytes of the header, Header_End included; variable-length payloads padded to 8 bytes.
Result<std::string> SerializeTaggedHeader(const TaggedHeader& header);

}  // namespace umbra::acquisition
