// core/little_endian.h against fixed byte strings (the layouts of PTU, UTT/1 and Optotune frames).
#include "core/little_endian.h"

#include <gtest/gtest.h>

#include <limits>

namespace umbra {
namespace {

template <typename T>
std::string Bytes(T value) {
  std::string out;
  AppendLittleEndian(&out, value);
  return out;
}

TEST(LittleEndian, WritesTheLeastSignificantByteFirst) {
  EXPECT_EQ(Bytes(std::uint8_t{0xAB}), "\xAB");
  EXPECT_EQ(Bytes(std::uint16_t{0x1234}), "\x34\x12");
  EXPECT_EQ(Bytes(std::int16_t{-2}), "\xFE\xFF");
  EXPECT_EQ(Bytes(std::uint32_t{0x11223344}), "\x44\x33\x22\x11");
  EXPECT_EQ(Bytes(std::int32_t{-1}), std::string(4, '\xFF'));
  EXPECT_EQ(Bytes(std::uint64_t{0x0102030405060708}), "\x08\x07\x06\x05\x04\x03\x02\x01");
  EXPECT_EQ(Bytes(1.0f), std::string("\x00\x00\x80\x3F", 4));
  EXPECT_EQ(Bytes(-2.5), std::string("\x00\x00\x00\x00\x00\x00\x04\xC0", 8));
}

TEST(LittleEndian, LoadsWhatItWrites) {
  const std::string bytes = Bytes(std::int64_t{-123456789012345}) + Bytes(0.1) + Bytes(-0.75f) +
                            Bytes(std::numeric_limits<std::uint32_t>::max()) + Bytes(std::int16_t{-300});
  EXPECT_EQ(LoadLittleEndian<std::int64_t>(bytes, 0), -123456789012345);
  EXPECT_EQ(LoadLittleEndian<double>(bytes, 8), 0.1);
  EXPECT_EQ(LoadLittleEndian<float>(bytes, 16), -0.75f);
  EXPECT_EQ(LoadLittleEndian<std::uint32_t>(bytes, 20), std::numeric_limits<std::uint32_t>::max());
  EXPECT_EQ(LoadLittleEndian<std::int16_t>(bytes.data() + 24), -300);
  const unsigned char raw[] = {0x50, 0x4E, 0x54, 0x32};
  EXPECT_EQ(LoadLittleEndian<std::uint32_t>(raw), 0x32544E50u);  // "PNT2", the journal's point magic
}

TEST(LittleEndian, ReadAdvancesAndStopsAtTheEnd) {
  const std::string bytes = Bytes(std::uint16_t{7}) + Bytes(std::uint32_t{9}) + "\x01";
  size_t pos = 0;
  std::uint16_t a = 0;
  std::uint32_t b = 0, c = 42;
  ASSERT_TRUE(ReadLittleEndian(bytes, &pos, &a));
  ASSERT_TRUE(ReadLittleEndian(bytes, &pos, &b));
  EXPECT_EQ(a, 7);
  EXPECT_EQ(b, 9u);
  EXPECT_EQ(pos, 6u);
  EXPECT_FALSE(ReadLittleEndian(bytes, &pos, &c));  // one byte left: nothing read, nothing moved
  EXPECT_EQ(c, 42u);
  EXPECT_EQ(pos, 6u);
  pos = 100;
  EXPECT_FALSE(ReadLittleEndian(bytes, &pos, &c));
}

}  // namespace
}  // namespace umbra
