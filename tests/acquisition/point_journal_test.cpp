#include "acquisition/point_journal.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "tests/support/test_support.h"

namespace umbra::acquisition {
namespace {

JournalPoint MakePoint(std::uint32_t step, std::uint32_t bins) {
  JournalPoint p;
  p.step = step;
  p.measurement = 100 + step;
  p.photons = 1000 + step;
  for (std::uint32_t b = 0; b < bins; ++b) p.counts.push_back(step * 1000 + b);
  return p;
}

TEST(PointJournal, AppendedPointsSurviveAndResume) {
  testing::TempDir dir;
  const std::string path = dir.file("scan.journal");
  const nlohmann::json header = {{"plan", {{"grid", {4, 4}}}}, {"bins", 8}};
  {
    auto j = PointJournal::Create(path, header);
    ASSERT_TRUE(j.ok()) << j.status().message();
    for (std::uint32_t s = 0; s < 3; ++s) ASSERT_TRUE(j->Append(MakePoint(s, 8)).ok());
  }
  auto resumed = PointJournal::Resume(path, header);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  ASSERT_EQ(resumed->points().size(), 3u);
  EXPECT_EQ(resumed->points()[2].counts, MakePoint(2, 8).counts);
  EXPECT_EQ(resumed->points()[2].measurement, 102u);
  ASSERT_TRUE(resumed->Append(MakePoint(3, 8)).ok());
  nlohmann::json read_header;
  auto points = PointJournal::ReadPoints(path, &read_header);
  ASSERT_TRUE(points.ok());
  EXPECT_EQ(points->size(), 4u);
  EXPECT_EQ(read_header, header);
}

TEST(PointJournal, PartialLastPointIsDroppedOnResume) {
  testing::TempDir dir;
  const std::string path = dir.file("scan.journal");
  const nlohmann::json header = {{"bins", 16}};
  {
    auto j = PointJournal::Create(path, header);
    ASSERT_TRUE(j.ok());
    ASSERT_TRUE(j->Append(MakePoint(0, 16)).ok());
    ASSERT_TRUE(j->Append(MakePoint(1, 16)).ok());
  }
  // The process died while writing point 1: cut the file in the middle of it.
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 20);
  auto resumed = PointJournal::Resume(path, header);
  ASSERT_TRUE(resumed.ok());
  ASSERT_EQ(resumed->points().size(), 1u);
  ASSERT_TRUE(resumed->Append(MakePoint(1, 16)).ok());
  nlohmann::json h;
  auto points = PointJournal::ReadPoints(path, &h);
  ASSERT_TRUE(points.ok());
  ASSERT_EQ(points->size(), 2u);
  EXPECT_EQ((*points)[1].counts, MakePoint(1, 16).counts);
}

TEST(PointJournal, CorruptPointIsNotTrusted) {
  testing::TempDir dir;
  const std::string path = dir.file("scan.journal");
  {
    auto j = PointJournal::Create(path, {{"bins", 4}});
    ASSERT_TRUE(j.ok());
    ASSERT_TRUE(j->Append(MakePoint(0, 4)).ok());
    ASSERT_TRUE(j->Append(MakePoint(1, 4)).ok());
  }
  std::string bytes = testing::ReadTextFile(path);
  bytes[bytes.size() - 8] ^= 0x5a;  // flip bits in the last point's counts
  testing::WriteTextFile(path, bytes);
  nlohmann::json h;
  auto points = PointJournal::ReadPoints(path, &h);
  ASSERT_TRUE(points.ok());
  EXPECT_EQ(points->size(), 1u);
}

TEST(PointJournal, RefusesToMixScans) {
  testing::TempDir dir;
  const std::string path = dir.file("scan.journal");
  ASSERT_TRUE(PointJournal::Create(path, {{"grid", {4, 4}}}).ok());
  auto again = PointJournal::Create(path, {{"grid", {4, 4}}});
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.status().message().find("--resume"), std::string::npos);
  auto other = PointJournal::Resume(path, {{"grid", {8, 8}}});
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.status().message().find("different scan"), std::string::npos);
  testing::WriteTextFile(dir.file("junk"), "not a journal at all");
  EXPECT_FALSE(PointJournal::Resume(dir.file("junk"), {}).ok());
}

}  // namespace
}  // namespace umbra::acquisition
