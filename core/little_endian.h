// Little-endian bytes of fixed-size integers and IEEE floats, whatever the host's byte order: the one byte
// reader/writer of the binary formats and wire protocols (PTU headers, the point journal, UTT/1, Optotune
// binary frames).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

namespace umbra {

template <typename T>
concept LittleEndianValue = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

namespace little_endian_detail {
template <size_t N>
using Bits = std::conditional_t<
    N == 1, std::uint8_t,
    std::conditional_t<N == 2, std::uint16_t, std::conditional_t<N == 4, std::uint32_t, std::uint64_t>>>;
}  // namespace little_endian_detail

// Appends the sizeof(T) bytes of `value`, least significant first.
template <LittleEndianValue T>
void AppendLittleEndian(std::string* out, T value) {
  using U = little_endian_detail::Bits<sizeof(T)>;
  const U bits = std::bit_cast<U>(value);
  for (size_t i = 0; i < sizeof(T); ++i) out->push_back(static_cast<char>((bits >> (8 * i)) & 0xFF));
}

// The T stored least significant byte first at `bytes` (sizeof(T) bytes; the caller checked the length).
template <LittleEndianValue T>
T LoadLittleEndian(const void* bytes) {
  using U = little_endian_detail::Bits<sizeof(T)>;
  const auto* p = static_cast<const unsigned char*>(bytes);
  U bits = 0;
  for (size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<U>(static_cast<U>(p[i]) << (8 * i));
  return std::bit_cast<T>(bits);
}

// The T at byte `at` of `bytes` (the caller checked at + sizeof(T) <= bytes.size()).
template <LittleEndianValue T>
T LoadLittleEndian(std::string_view bytes, size_t at) {
  return LoadLittleEndian<T>(bytes.data() + at);
}

// Reads the T at *pos and advances *pos past it; false (nothing read) when fewer than sizeof(T) bytes are
// left.
template <LittleEndianValue T>
bool ReadLittleEndian(std::string_view bytes, size_t* pos, T* value) {
  if (*pos > bytes.size() || bytes.size() - *pos < sizeof(T)) return false;
  *value = LoadLittleEndian<T>(bytes.data() + *pos);
  *pos += sizeof(T);
  return true;
}

}  // namespace umbra
