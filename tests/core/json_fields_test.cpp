// core/json_fields.h: absent keys keep the default, wrong types are one FieldError naming file and field.
#include "core/json_fields.h"

#include <gtest/gtest.h>

namespace umbra {
namespace {

const nlohmann::json kObject = nlohmann::json::parse(R"({
  "rate": 2.5, "count": 7, "big": 3000000000, "negative": -4, "name": "emg",
  "list": [1, 2.5, -3], "mixed": [1, "two"], "flag": true
})");

void ExpectFieldError(const Status& s, const std::string& words) {
  EXPECT_EQ(s.code(), StatusCode::kFormatError) << s.ToString();
  EXPECT_EQ(s.message(), "f.json: field '" + words) << s.ToString();
}

TEST(JsonFields, ReadsPresentFieldsAndKeepsDefaultsForAbsentOnes) {
  double rate = 1.0, absent = 9.0;
  int count = 0, negative = 0, absent_int = 5;
  std::uint64_t big = 0;
  std::string name;
  std::vector<double> list, absent_list = {4.0};
  ASSERT_TRUE(ReadNumber(kObject, "rate", "f.json", "", &rate).ok());
  ASSERT_TRUE(ReadNumber(kObject, "count", "f.json", "", &absent).ok());  // an integer is a number
  EXPECT_EQ(absent, 7.0);
  absent = 9.0;
  ASSERT_TRUE(ReadNumber(kObject, "nope", "f.json", "", &absent).ok());
  ASSERT_TRUE(ReadInteger(kObject, "count", "f.json", "", &count).ok());
  ASSERT_TRUE(ReadInteger(kObject, "negative", "f.json", "", &negative).ok());
  ASSERT_TRUE(ReadInteger(kObject, "nope", "f.json", "", &absent_int).ok());
  ASSERT_TRUE(ReadUnsigned(kObject, "big", "f.json", "", &big).ok());
  ASSERT_TRUE(ReadString(kObject, "name", "f.json", "", &name).ok());
  ASSERT_TRUE(ReadNumberArray(kObject, "list", "f.json", "", &list).ok());
  ASSERT_TRUE(ReadNumberArray(kObject, "nope", "f.json", "", &absent_list).ok());
  EXPECT_EQ(rate, 2.5);
  EXPECT_EQ(absent, 9.0);
  EXPECT_EQ(count, 7);
  EXPECT_EQ(negative, -4);
  EXPECT_EQ(absent_int, 5);
  EXPECT_EQ(big, 3000000000u);
  EXPECT_EQ(name, "emg");
  EXPECT_EQ(list, (std::vector<double>{1, 2.5, -3}));
  EXPECT_EQ(absent_list, (std::vector<double>{4.0}));
}

TEST(JsonFields, WrongTypesNameTheFileTheDottedFieldAndWhatCame) {
  double d = 0;
  int i = 0;
  std::uint64_t u = 0;
  std::string s;
  std::vector<double> v = {8.0};
  ExpectFieldError(ReadNumber(kObject, "name", "f.json", "irf.", &d),
                   "irf.name': must be a number (got string)");
  ExpectFieldError(ReadInteger(kObject, "rate", "f.json", "", &i), "rate': must be an integer (got number)");
  ExpectFieldError(ReadInteger(kObject, "big", "f.json", "", &i), "big': integer 3000000000 is out of range");
  ExpectFieldError(ReadUnsigned(kObject, "negative", "f.json", "", &u),
                   "negative': must be a non-negative integer (got number)");
  ExpectFieldError(ReadString(kObject, "flag", "f.json", "", &s), "flag': must be a string (got boolean)");
  ExpectFieldError(ReadNumberArray(kObject, "mixed", "f.json", "irf.", &v),
                   "irf.mixed': must be an array of numbers (got string)");
  ExpectFieldError(ReadNumberArray(kObject, "rate", "f.json", "", &v),
                   "rate': must be an array of numbers (got number)");
  EXPECT_EQ(v, (std::vector<double>{8.0}));  // nothing half-read
  EXPECT_EQ(d, 0.0);
  EXPECT_EQ(i, 0);
}

}  // namespace
}  // namespace umbra
