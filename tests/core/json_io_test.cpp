// core/json_io.h: JSON files round trip; bad input names the file.
#include "core/json_io.h"

#include <gtest/gtest.h>

#include "tests/core/io_test_util.h"
#include "tests/support/test_support.h"

namespace umbra {
namespace {

using testing::TempDir;

TEST(JsonIo, RoundTripAndBadInput) {
  TempDir dir;
  const nlohmann::json j = {{"mode", "confocal"}, {"grid", {32, 32}}, {"wall_size_m", 1.5}};
  ASSERT_TRUE(WriteJsonFile(dir.file("p.json"), j).ok());
  auto back = ReadJsonFile(dir.file("p.json"));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, j);
  testing::WriteTextFile(dir.file("bad.json"), "{\"mode\": ");
  testing::ExpectOneLineNaming(ReadJsonFile(dir.file("bad.json")).status(), "bad.json", "not valid JSON");
  testing::WriteTextFile(dir.file("empty.json"), " \n");
  testing::ExpectOneLineNaming(ReadJsonFile(dir.file("empty.json")).status(), "empty.json", "empty");
  testing::ExpectOneLineNaming(ReadJsonFile(dir.file("none.json")).status(), "none.json", "not found");
}

}  // namespace
}  // namespace umbra
