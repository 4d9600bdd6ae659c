// The tagged header: every tag type read and written, 8-byte alignment, Header_End, bad headers.
#include <gtest/gtest.h>

#include <cstring>

#include "acquisition/ptu_header.h"

namespace umbra::acquisition {
namespace {

TaggedHeader AllTagTypes() {
  TaggedHeader h;
  h.tags = {
      Tag::Empty("Fast_Load_End"),
      Tag::Bool("HWMarkers_Enabled", true, 0),
      Tag::Bool("HWMarkers_Enabled", false, 1),
      Tag::Int("TTResult_NumberOfRecords", -123456789012345),
      Tag::BitSet("TTResult_MDescWarningFlags", 0x8000000000000001ull),
      Tag::Color("UsrColor", 0x00FF00ull),
      Tag::Float("MeasDesc_Resolution", 6.4e-11),
      Tag::DateTime("File_CreatingTime", 44999.69331447917),
      Tag::FloatArray("UsrArray", {1.5, -2.25, 1e300}),
      Tag::FloatArray("UsrEmptyArray", {}),
      Tag::AnsiString("File_Comment", "odd length"),
      Tag::AnsiString("CreatorSW_Name", "1234567"),                // 7 bytes + NUL = 8: no padding
      Tag::WideString("UsrWide", "Grüße, 光子 \xF0\x9F\x94\xA6"),  // BMP and a surrogate pair
      Tag::Blob("UsrBlob", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}),
  };
  return h;
}

TEST(TaggedHeader, EveryTagTypeRoundTrips) {
  const TaggedHeader h = AllTagTypes();
  const auto bytes = SerializeTaggedHeader(h);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  ASSERT_EQ(bytes->size() % 8, 0u);
  const MemoryByteSource src(bytes->data(), bytes->size());
  const auto back = ParseTaggedHeader(src, "mem.ptu");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->magic, "PQTTTR");
  EXPECT_EQ(back->version, "1.0.00");
  EXPECT_EQ(back->data_offset, bytes->size());
  ASSERT_EQ(back->tags.size(), h.tags.size());
  for (size_t i = 0; i < h.tags.size(); ++i) {
    EXPECT_TRUE(back->tags[i] == h.tags[i]) << h.tags[i].name() << " (" << TagTypeName(h.tags[i].type) << ")";
    EXPECT_EQ(back->tags[i].offset % 8, 0u) << "tag " << h.tags[i].name() << " not 8-byte aligned";
  }
  EXPECT_EQ(back->Find("UsrWide")->text, "Grüße, 光子 \xF0\x9F\x94\xA6");
  EXPECT_EQ(back->Find("HWMarkers_Enabled", 1)->int_value, 0);
  EXPECT_EQ(*back->GetInt("mem.ptu", "TTResult_NumberOfRecords"), -123456789012345);
  EXPECT_DOUBLE_EQ(*back->GetFloat("mem.ptu", "MeasDesc_Resolution"), 6.4e-11);
  EXPECT_FALSE(back->GetInt("mem.ptu", "MeasDesc_Resolution").ok());  // wrong type
  const auto missing = back->GetFloat("mem.ptu", "Nope");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("Nope"), std::string::npos);
  // Re-serialising what was read gives the same bytes.
  EXPECT_EQ(*SerializeTaggedHeader(*back), *bytes);
}

TEST(TaggedHeader, WideStringIsUtf16OnDisk) {
  TaggedHeader h;
  h.tags = {Tag::WideString("W", "Aé")};
  const std::string bytes = *SerializeTaggedHeader(h);
  // 16 preamble bytes, 48 tag bytes, then 'A' 0 'é'(0xE9) 0, NUL NUL, padded to 8.
  std::int64_t len = 0;
  std::memcpy(&len, bytes.data() + 16 + 40, 8);
  EXPECT_EQ(len, 8);
  EXPECT_EQ(static_cast<unsigned char>(bytes[64]), 'A');
  EXPECT_EQ(static_cast<unsigned char>(bytes[65]), 0);
  EXPECT_EQ(static_cast<unsigned char>(bytes[66]), 0xE9);
  EXPECT_EQ(static_cast<unsigned char>(bytes[67]), 0);
}

std::string ValidHeader() { return *SerializeTaggedHeader(AllTagTypes()); }

void ExpectError(const std::string& bytes, const std::string& needle, const HeaderLimits& limits = {}) {
  const MemoryByteSource src(bytes.data(), bytes.size());
  const auto r = ParseTaggedHeader(src, "bad.ptu", limits);
  ASSERT_FALSE(r.ok()) << "expected an error containing '" << needle << "'";
  EXPECT_NE(r.status().message().find("bad.ptu: byte "), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
}

TEST(TaggedHeader, BadInputNamesTheByteOffset) {
  std::string b = ValidHeader();
  std::string wrong = b;
  wrong[0] = 'X';
  ExpectError(wrong, "wrong magic");
  ExpectError(b.substr(0, 10), "too short");
  ExpectError(b.substr(0, b.size() - 20), "truncated header");
  // A string tag whose length claims 1 TiB.
  std::string huge = b;
  const size_t comment = b.find("File_Comment");
  ASSERT_NE(comment, std::string::npos);
  const std::int64_t tib = std::int64_t{1} << 40;
  std::memcpy(huge.data() + comment + 40, &tib, 8);
  ExpectError(huge,
              "byte " + std::to_string(comment) + ": tag 'File_Comment' (AnsiString): length 1099511627776");
  // A length within the limits but past the end of the file.
  std::string past = b;
  const std::int64_t big = 1 << 20;
  std::memcpy(past.data() + comment + 40, &big, 8);
  ExpectError(past, "runs past the end of the file");
  // Negative length.
  const std::int64_t neg = -8;
  std::memcpy(past.data() + comment + 40, &neg, 8);
  ExpectError(past, "out of range");
  // Unknown tag type.
  std::string type = b;
  const std::uint32_t bogus = 0x12345678;
  std::memcpy(type.data() + comment + 36, &bogus, 4);
  ExpectError(type, "unknown tag type 0x12345678");
  // Float8Array whose length is not a multiple of 8.
  std::string arr = b;
  const size_t a = b.find("UsrArray");
  std::int64_t odd = 0;
  std::memcpy(&odd, arr.data() + a + 40, 8);
  odd -= 3;
  std::memcpy(arr.data() + a + 40, &odd, 8);
  ExpectError(arr, "not a whole number of doubles");
  // Limits cap the number of tags.
  HeaderLimits few;
  few.max_tags = 3;
  ExpectError(b, "too many tags", few);
}

TEST(TaggedHeader, TDateTimeConversion) {
  EXPECT_DOUBLE_EQ(TDateTimeToUnixSeconds(25569.0), 0.0);
  EXPECT_DOUBLE_EQ(TDateTimeToUnixSeconds(25570.5), 86400.0 * 1.5);
  EXPECT_NEAR(UnixSecondsToTDateTime(TDateTimeToUnixSeconds(44999.69331447917)), 44999.69331447917, 1e-9);
}

TEST(TaggedHeader, SerializeRejectsBadIdents) {
  TaggedHeader h;
  h.tags = {Tag::Int(std::string(32, 'x'), 1)};
  EXPECT_FALSE(SerializeTaggedHeader(h).ok());
  h.tags = {Tag::Int("", 1)};
  EXPECT_FALSE(SerializeTaggedHeader(h).ok());
}

}  // namespace
}  // namespace umbra::acquisition
