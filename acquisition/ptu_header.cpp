#include "acquisition/ptu_header.h"

#include <fmt/format.h>
#include <bit>
#include <cstring>

#include "core/little_endian.h"

namespace umbra::acquisition {
namespace {

constexpr size_t kTagBytes = 48;
constexpr size_t kIdentBytes = 32;
constexpr double kUnixEpochInTDateTime = 25569.0;  // days from 1899-12-30 to 1970-01-01
constexpr double kSecondsPerDay = 86400.0;

Status At(const std::string& file, std::uint64_t offset, const std::string& problem) {
  return FormatError(fmt::format("{}: byte {}: {}", file, offset, problem));
}

bool IsVariableLength(TagType t) {
  return t == TagType::kFloat8Array || t == TagType::kAnsiString || t == TagType::kWideString ||
         t == TagType::kBinaryBlob;
}

std::uint64_t Pad8(std::uint64_t n) { return (n + 7) & ~std::uint64_t{7}; }

void AppendUtf8(std::string* out, std::uint32_t cp) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

// UTF-16LE up to the first NUL -> UTF-8; unpaired surrogates become U+FFFD.
std::string Utf16ToUtf8(const std::uint8_t* p, size_t bytes) {
  std::string out;
  const size_t n = bytes / 2;
  for (size_t i = 0; i < n; ++i) {
    std::uint32_t u = LoadLittleEndian<std::uint16_t>(p + 2 * i);
    if (u == 0) break;
    if (u >= 0xD800 && u < 0xDC00 && i + 1 < n) {
      const std::uint32_t v = LoadLittleEndian<std::uint16_t>(p + 2 * i + 2);
      if (v >= 0xDC00 && v < 0xE000) {
        AppendUtf8(&out, 0x10000 + ((u - 0xD800) << 10) + (v - 0xDC00));
        ++i;
        continue;
      }
    }
    if (u >= 0xD800 && u < 0xE000) u = 0xFFFD;
    AppendUtf8(&out, u);
  }
  return out;
}

// UTF-8 -> UTF-16LE code units; invalid bytes become U+FFFD.
std::vector<std::uint16_t> Utf8ToUtf16(const std::string& s) {
  std::vector<std::uint16_t> out;
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::uint32_t cp = 0xFFFD;
    size_t len = 1;
    if (c < 0x80) {
      cp = c;
    } else if ((c >> 5) == 0x6 && i + 1 < s.size()) {
      cp = ((c & 0x1F) << 6) | (s[i + 1] & 0x3F);
      len = 2;
    } else if ((c >> 4) == 0xE && i + 2 < s.size()) {
      cp = ((c & 0x0F) << 12) | ((s[i + 1] & 0x3F) << 6) | (s[i + 2] & 0x3F);
      len = 3;
    } else if ((c >> 3) == 0x1E && i + 3 < s.size()) {
      cp = ((c & 0x07) << 18) | ((s[i + 1] & 0x3F) << 12) | ((s[i + 2] & 0x3F) << 6) | (s[i + 3] & 0x3F);
      len = 4;
    }
    i += len;
    if (cp >= 0x10000) {
      cp -= 0x10000;
      out.push_back(static_cast<std::uint16_t>(0xD800 + (cp >> 10)));
      out.push_back(static_cast<std::uint16_t>(0xDC00 + (cp & 0x3FF)));
    } else {
      out.push_back(static_cast<std::uint16_t>(cp));
    }
  }
  return out;
}

Tag Fixed(std::string ident, std::int32_t index, TagType type, std::int64_t v) {
  Tag t;
  t.ident = std::move(ident);
  t.index = index;
  t.type = type;
  t.int_value = v;
  return t;
}

}  // namespace

const char* TagTypeName(TagType type) {
  switch (type) {
    case TagType::kEmpty8:
      return "Empty8";
    case TagType::kBool8:
      return "Bool8";
    case TagType::kInt8:
      return "Int8";
    case TagType::kBitSet64:
      return "BitSet64";
    case TagType::kColor8:
      return "Color8";
    case TagType::kFloat8:
      return "Float8";
    case TagType::kTDateTime:
      return "TDateTime";
    case TagType::kFloat8Array:
      return "Float8Array";
    case TagType::kAnsiString:
      return "AnsiString";
    case TagType::kWideString:
      return "WideString";
    case TagType::kBinaryBlob:
      return "BinaryBlob";
  }
  return "unknown";
}

bool IsKnownTagType(std::uint32_t type) {
  switch (static_cast<TagType>(type)) {
    case TagType::kEmpty8:
    case TagType::kBool8:
    case TagType::kInt8:
    case TagType::kBitSet64:
    case TagType::kColor8:
    case TagType::kFloat8:
    case TagType::kTDateTime:
    case TagType::kFloat8Array:
    case TagType::kAnsiString:
    case TagType::kWideString:
    case TagType::kBinaryBlob:
      return true;
  }
  return false;
}

Tag Tag::Empty(std::string ident, std::int32_t index) {
  return Fixed(std::move(ident), index, TagType::kEmpty8, 0);
}
Tag Tag::Bool(std::string ident, bool value, std::int32_t index) {
  // PicoQuant software writes True as -1 (all bits set), as Delphi does.
  return Fixed(std::move(ident), index, TagType::kBool8, value ? -1 : 0);
}
Tag Tag::Int(std::string ident, std::int64_t value, std::int32_t index) {
  return Fixed(std::move(ident), index, TagType::kInt8, value);
}
Tag Tag::BitSet(std::string ident, std::uint64_t value, std::int32_t index) {
  return Fixed(std::move(ident), index, TagType::kBitSet64, static_cast<std::int64_t>(value));
}
Tag Tag::Color(std::string ident, std::uint64_t value, std::int32_t index) {
  return Fixed(std::move(ident), index, TagType::kColor8, static_cast<std::int64_t>(value));
}
Tag Tag::Float(std::string ident, double value, std::int32_t index) {
  Tag t = Fixed(std::move(ident), index, TagType::kFloat8, 0);
  t.float_value = value;
  return t;
}
Tag Tag::DateTime(std::string ident, double days, std::int32_t index) {
  Tag t = Fixed(std::move(ident), index, TagType::kTDateTime, 0);
  t.float_value = days;
  return t;
}
Tag Tag::FloatArray(std::string ident, std::vector<double> values, std::int32_t index) {
  Tag t = Fixed(std::move(ident), index, TagType::kFloat8Array, 0);
  t.floats = std::move(values);
  return t;
}
Tag Tag::AnsiString(std::string ident, std::string value, std::int32_t index) {
  Tag t = Fixed(std::move(ident), index, TagType::kAnsiString, 0);
  t.text = std::move(value);
  return t;
}
Tag Tag::WideString(std::string ident, std::string utf8, std::int32_t index) {
  Tag t = Fixed(std::move(ident), index, TagType::kWideString, 0);
  t.text = std::move(utf8);
  return t;
}
Tag Tag::Blob(std::string ident, std::vector<std::uint8_t> bytes, std::int32_t index) {
  Tag t = Fixed(std::move(ident), index, TagType::kBinaryBlob, 0);
  t.blob = std::move(bytes);
  return t;
}

std::string Tag::name() const { return index >= 0 ? fmt::format("{}({})", ident, index) : ident; }

bool Tag::operator==(const Tag& o) const {
  if (ident != o.ident || index != o.index || type != o.type) return false;
  switch (type) {
    case TagType::kFloat8:
    case TagType::kTDateTime:
      return std::memcmp(&float_value, &o.float_value, sizeof(double)) == 0;
    case TagType::kFloat8Array:
      return floats == o.floats;
    case TagType::kAnsiString:
    case TagType::kWideString:
      return text == o.text;
    case TagType::kBinaryBlob:
      return blob == o.blob;
    case TagType::kBool8:
      return (int_value != 0) == (o.int_value != 0);
    default:
      return int_value == o.int_value;
  }
}

double TDateTimeToUnixSeconds(double days) { return (days - kUnixEpochInTDateTime) * kSecondsPerDay; }
double UnixSecondsToTDateTime(double seconds) { return seconds / kSecondsPerDay + kUnixEpochInTDateTime; }

const Tag* TaggedHeader::Find(const std::string& ident, std::int32_t index) const {
  for (const Tag& t : tags) {
    if (t.ident == ident && t.index == index) return &t;
  }
  return nullptr;
}

Result<std::int64_t> TaggedHeader::GetInt(const std::string& file, const std::string& ident,
                                          std::int32_t index) const {
  const Tag* t = Find(ident, index);
  if (t == nullptr) return FieldError(file, ident, "missing from the header");
  if (t->type != TagType::kInt8) {
    return FieldError(file, ident, fmt::format("expected an Int8 tag, found {}", TagTypeName(t->type)));
  }
  return t->int_value;
}

Result<double> TaggedHeader::GetFloat(const std::string& file, const std::string& ident,
                                      std::int32_t index) const {
  const Tag* t = Find(ident, index);
  if (t == nullptr) return FieldError(file, ident, "missing from the header");
  if (t->type != TagType::kFloat8) {
    return FieldError(file, ident, fmt::format("expected a Float8 tag, found {}", TagTypeName(t->type)));
  }
  return t->float_value;
}

void TaggedHeader::Set(Tag tag) {
  for (Tag& t : tags) {
    if (t.ident == tag.ident && t.index == tag.index) {
      t = std::move(tag);
      return;
    }
  }
  tags.push_back(std::move(tag));
}

Status MemoryByteSource::Read(std::uint64_t offset, size_t n, void* out) const {
  if (offset > size_ || n > size_ - offset) return FormatError("read past the end");
  std::memcpy(out, data_ + offset, n);
  return Status::Ok();
}

Status HeaderLimits::Validate() const {
  if (max_tag_payload_bytes == 0 || max_header_bytes == 0 || max_tags == 0) {
    return InvalidArgumentError("header limits must be positive");
  }
  return Status::Ok();
}

Result<TaggedHeader> ParseTaggedHeader(const ByteSource& source, const std::string& file,
                                       const HeaderLimits& limits) {
  UMBRA_RETURN_IF_ERROR(limits.Validate());
  const std::uint64_t size = source.size();
  TaggedHeader header;
  char preamble[16];
  if (size < 16)
    return At(file, 0, fmt::format("file of {} bytes is too short for a PicoQuant header", size));
  UMBRA_RETURN_IF_ERROR(source.Read(0, 16, preamble));
  const std::string magic(preamble, strnlen(preamble, 8));
  if (magic != kPtuMagic && magic != kPhuMagic) {
    return At(file, 0, "wrong magic: not a PicoQuant PTU/PHU file (expected \"PQTTTR\" or \"PQHISTO\")");
  }
  header.magic = magic;
  header.version.assign(preamble + 8, strnlen(preamble + 8, 8));

  std::uint64_t offset = 16;
  for (;;) {
    if (header.tags.size() >= limits.max_tags) return At(file, offset, "too many tags before Header_End");
    if (offset > limits.max_header_bytes) {
      return At(file, offset, fmt::format("no Header_End within {} bytes", limits.max_header_bytes));
    }
    if (size - offset < kTagBytes) {
      return At(file, offset, "truncated header: the file ends inside a tag (no Header_End)");
    }
    std::uint8_t raw[kTagBytes];
    UMBRA_RETURN_IF_ERROR(source.Read(offset, kTagBytes, raw));
    Tag tag;
    tag.offset = offset;
    tag.ident.assign(reinterpret_cast<const char*>(raw),
                     strnlen(reinterpret_cast<const char*>(raw), kIdentBytes));
    tag.index = LoadLittleEndian<std::int32_t>(raw + 32);
    const auto type = LoadLittleEndian<std::uint32_t>(raw + 36);
    const auto value = LoadLittleEndian<std::int64_t>(raw + 40);
    if (!IsKnownTagType(type)) {
      return At(file, offset, fmt::format("tag '{}': unknown tag type 0x{:08x}", tag.ident, type));
    }
    tag.type = static_cast<TagType>(type);
    tag.int_value = value;
    offset += kTagBytes;
    if (tag.type == TagType::kFloat8 || tag.type == TagType::kTDateTime) {
      tag.float_value = std::bit_cast<double>(value);
      tag.int_value = 0;
    }
    if (IsVariableLength(tag.type)) {
      tag.int_value = 0;
      const std::uint64_t len = static_cast<std::uint64_t>(value);
      if (value < 0 || len > limits.max_tag_payload_bytes) {
        return At(file, tag.offset,
                  fmt::format("tag '{}' ({}): length {} is out of range (limit {} bytes)", tag.name(),
                              TagTypeName(tag.type), value, limits.max_tag_payload_bytes));
      }
      if (len > size - offset) {
        return At(file, tag.offset,
                  fmt::format("tag '{}': length {} runs past the end of the file ({} bytes)", tag.name(), len,
                              size));
      }
      std::vector<std::uint8_t> payload(len);
      if (len > 0) UMBRA_RETURN_IF_ERROR(source.Read(offset, len, payload.data()));
      switch (tag.type) {
        case TagType::kFloat8Array:
          if (len % sizeof(double) != 0) {
            return At(file, tag.offset,
                      fmt::format("tag '{}': Float8Array of {} bytes is not a whole number of "
                                  "doubles",
                                  tag.name(), len));
          }
          tag.floats.resize(len / sizeof(double));
          for (size_t i = 0; i < tag.floats.size(); ++i)
            tag.floats[i] = LoadLittleEndian<double>(payload.data() + i * sizeof(double));
          break;
        case TagType::kAnsiString:
          if (len > 0) {
            tag.text.assign(reinterpret_cast<const char*>(payload.data()),
                            strnlen(reinterpret_cast<const char*>(payload.data()), len));
          }
          break;
        case TagType::kWideString:
          tag.text = Utf16ToUtf8(payload.data(), len);
          break;
        default:
          tag.blob = std::move(payload);
          break;
      }
      offset += len;
    }
    if (tag.ident == kHeaderEnd) break;
    header.tags.push_back(std::move(tag));
  }
  header.data_offset = offset;
  return header;
}

Result<std::string> SerializeTaggedHeader(const TaggedHeader& header) {
  if (header.magic != kPtuMagic && header.magic != kPhuMagic) {
    return InvalidArgumentError(fmt::format("header magic '{}' is neither PQTTTR nor PQHISTO", header.magic));
  }
  if (header.version.size() > 7) return InvalidArgumentError("header version longer than 7 characters");
  std::string out(16, '\0');
  std::memcpy(out.data(), header.magic.data(), header.magic.size());
  std::memcpy(out.data() + 8, header.version.data(), header.version.size());
  auto put_tag = [&](const Tag& tag) -> Status {
    if (tag.ident.empty() || tag.ident.size() >= kIdentBytes) {
      return InvalidArgumentError(fmt::format("tag ident '{}' must have 1 to 31 characters", tag.ident));
    }
    std::string payload;
    std::int64_t value = tag.int_value;
    switch (tag.type) {
      case TagType::kFloat8:
      case TagType::kTDateTime:
        value = std::bit_cast<std::int64_t>(tag.float_value);
        break;
      case TagType::kFloat8Array:
        for (double f : tag.floats) AppendLittleEndian(&payload, f);
        break;
      case TagType::kAnsiString:
        payload = tag.text;
        payload.push_back('\0');
        break;
      case TagType::kWideString:
        for (std::uint16_t u : Utf8ToUtf16(tag.text)) AppendLittleEndian(&payload, u);
        AppendLittleEndian(&payload, std::uint16_t{0});
        break;
      case TagType::kBinaryBlob:
        payload.assign(tag.blob.begin(), tag.blob.end());
        break;
      case TagType::kBool8:
        value = tag.int_value != 0 ? -1 : 0;
        break;
      default:
        break;
    }
    if (IsVariableLength(tag.type)) {
      payload.resize(Pad8(payload.size()), '\0');  // every tag starts on an 8-byte boundary
      value = static_cast<std::int64_t>(payload.size());
    }
    char ident[kIdentBytes] = {};
    std::memcpy(ident, tag.ident.data(), tag.ident.size());
    out.append(ident, kIdentBytes);
    AppendLittleEndian(&out, tag.index);
    AppendLittleEndian(&out, static_cast<std::uint32_t>(tag.type));
    AppendLittleEndian(&out, value);
    out += payload;
    return Status::Ok();
  };
  for (const Tag& tag : header.tags) {
    if (tag.ident == kHeaderEnd) continue;
    UMBRA_RETURN_IF_ERROR(put_tag(tag));
  }
  UMBRA_RETURN_IF_ERROR(put_tag(Tag::Empty(kHeaderEnd)));
  return out;
}

}  // namespace umbra::acquisition
