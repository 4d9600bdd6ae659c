// PTU files: the real recordings in ../shared/data/picoquant, the writer, and bad files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>

#include "acquisition/ptu_capture.h"
#include "acquisition/ptu_file.h"
#include "acquisition/ptu_stats.h"
#include "acquisition/t3_histogrammer.h"
#include "core/tttr/event_codec.h"
#include "core/version.h"
#include "tests/acquisition/ptu_test_util.h"
#include "tests/support/test_support.h"

namespace umbra::acquisition {
namespace {

using umbra::testing::SharedDataPath;
using umbra::testing::TempDir;

constexpr const char* kHydraT3 = "picoquant/hydraharp_v2_t3.ptu";
constexpr const char* kPicoT2 = "picoquant/picoharp300_t2.ptu";

std::vector<std::uint32_t> ReadAll(PtuReader& r) {
  std::vector<std::uint32_t> all(r.info().num_records);
  std::span<std::uint32_t> rest(all);
  while (!rest.empty()) {
    const auto n = r.Read(rest.subspan(0, std::min<size_t>(rest.size(), 4096)));
    EXPECT_TRUE(n.ok());
    if (!n.ok() || *n == 0) break;
    rest = rest.subspan(*n);
  }
  return all;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void WriteBytes(const std::string& path, const std::string& b) {
  std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
}

TEST(RealPtu, HydraHarpV2T3HeaderAndEvents) {
  UMBRA_REQUIRE_SHARED_DATA(kHydraT3);
  auto reader = PtuReader::Open(SharedDataPath(kHydraT3));
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const PtuInfo& info = (*reader)->info();
  EXPECT_EQ(info.format.code, 0x01010304u);
  EXPECT_EQ(info.num_records, 106349u);
  EXPECT_EQ(info.data_offset, 5800u);
  EXPECT_DOUBLE_EQ(info.resolution_s, 6.399999974426862e-11);
  EXPECT_DOUBLE_EQ(info.global_resolution_s, 2.000016000128001e-07);
  EXPECT_EQ(info.sync_rate_hz, 4999960.0);
  EXPECT_EQ(info.header.Find("HW_Type")->text, "HydraHarp");
  EXPECT_EQ(*info.header.GetInt("f", "MeasDesc_AcquisitionTime"), 10000);  // ms: 10 s

  const auto stats = ScanPtu(**reader, 1000);  // small chunks: the unwrapping carries across them
  ASSERT_TRUE(stats.ok()) << stats.status().ToString();
  EXPECT_EQ(stats->records, 106349u);
  EXPECT_EQ(stats->photons, 77883u);
  EXPECT_EQ((std::map<int, std::uint64_t>(stats->channels)),
            (std::map<int, std::uint64_t>{{0, 45012}, {1, 32871}}));
  EXPECT_EQ(stats->markers, 0u);
  EXPECT_EQ(stats->syncs, 0u);
  EXPECT_EQ(stats->overflow_records, 28466u);
  EXPECT_EQ(stats->overflows, 48827u);  // counted overflow records: more wraps than records
  ASSERT_TRUE(stats->first_photon && stats->last_photon);
  EXPECT_EQ(stats->first_photon->channel, 1);
  EXPECT_EQ(stats->first_photon->time, 1569u);
  EXPECT_EQ(stats->first_photon->dtime, 382);
  // T3 true time: nsync x sync period + dtime x resolution.
  EXPECT_NEAR(stats->first_photon->time_ps, 1569 * 200001.6000128001 + 382 * 63.99999974426862, 1e-3);
  EXPECT_NEAR(stats->first_photon->time_ps, 313826958.420, 1e-2);
  EXPECT_EQ(stats->last_photon->channel, 0);
  EXPECT_EQ(stats->last_photon->time, 49999358u);
  EXPECT_EQ(stats->last_photon->dtime, 1043);
  EXPECT_NEAR(stats->last_photon->time_ps, 9999951666364.797, 1.0);

  const nlohmann::json j = PtuSummaryJson(info, *stats);
  for (const char* key : {"record_type", "records", "photons", "markers", "overflows", "global_resolution_s",
                          "resolution_s", "sync_rate_hz", "channels", "last_photon_time_ps"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["record_type"], "0x01010304");
  EXPECT_EQ(j["channels"]["0"], 45012);
  EXPECT_EQ(j["channels"]["1"], 32871);
}

TEST(RealPtu, HydraHarpV2T3DtimeHistograms) {
  UMBRA_REQUIRE_SHARED_DATA(kHydraT3);
  auto reader = PtuReader::Open(SharedDataPath(kHydraT3));
  ASSERT_TRUE(reader.ok());
  const PtuInfo& info = (*reader)->info();
  T3HistogramOptions o;
  o.channels = {0, 1};
  auto h = T3Histogrammer::Create(info.format, info.global_resolution_s, info.resolution_s, o);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  const auto records = ReadAll(**reader);
  ASSERT_TRUE(h->Feed(records).ok());
  h->Finish();
  ASSERT_EQ(h->finished_points(), 1);
  ASSERT_EQ(h->bins(), 32768);
  auto check = [&](int slot, std::uint64_t sum, int peak_bin, std::uint32_t peak) {
    const auto hist = h->histogram(0, slot);
    std::uint64_t total = 0;
    for (std::uint32_t c : hist) total += c;
    EXPECT_EQ(total, sum);
    const auto it = std::max_element(hist.begin(), hist.end());
    EXPECT_EQ(it - hist.begin(), peak_bin);
    EXPECT_EQ(*it, peak);
  };
  check(0, 45012, 60, 138);
  check(1, 32871, 66, 91);
  EXPECT_EQ(h->histogram(0, 0)[3125], 0u);  // nothing beyond dtime 3124 (one 200 ns sync period / 64 ps)
  // 64 ps -> 256 ps bins (4 dtime values each): the peak moves to bin 15 and the sum is kept.
  o.bin_width_s = 4 * info.resolution_s;
  o.bins = 800;
  auto coarse = T3Histogrammer::Create(info.format, info.global_resolution_s, info.resolution_s, o);
  ASSERT_TRUE(coarse->Feed(records).ok());
  coarse->Finish();
  std::uint64_t total = 0;
  for (std::uint32_t c : coarse->histogram(0, 0)) total += c;
  EXPECT_EQ(total, 45012u);
  const auto hist = h->histogram(0, 0);
  for (int b = 0; b < 800; ++b) {
    ASSERT_EQ(coarse->histogram(0, 0)[b], hist[4 * b] + hist[4 * b + 1] + hist[4 * b + 2] + hist[4 * b + 3]);
  }
}

TEST(RealPtu, PicoHarpT2HeaderAndEvents) {
  UMBRA_REQUIRE_SHARED_DATA(kPicoT2);
  auto reader = PtuReader::Open(SharedDataPath(kPicoT2));
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const PtuInfo& info = (*reader)->info();
  EXPECT_EQ(info.format.code, 0x00010203u);
  EXPECT_EQ(info.num_records, 929254u);
  EXPECT_DOUBLE_EQ(info.global_resolution_s, 4e-12);
  EXPECT_DOUBLE_EQ(info.resolution_s, 4.000000000000001e-12);
  EXPECT_EQ(info.sync_rate_hz, 70198.0);
  const auto stats = ScanPtu(**reader);
  ASSERT_TRUE(stats.ok()) << stats.status().ToString();
  EXPECT_EQ(stats->photons, 920177u);
  EXPECT_EQ((std::map<int, std::uint64_t>(stats->channels)),
            (std::map<int, std::uint64_t>{{0, 531477}, {1, 388700}}));
  EXPECT_EQ(stats->overflows, 9077u);
  EXPECT_EQ(stats->overflow_records, 9077u);
  EXPECT_EQ(stats->markers, 0u);
  // T2 true time: timetag x global resolution.
  EXPECT_EQ(stats->first_photon->time, 32486569u);
  EXPECT_EQ(stats->first_photon->channel, 0);
  EXPECT_NEAR(stats->first_photon->time_ps, 129946276.0, 1e-3);
  EXPECT_EQ(stats->last_photon->time, 1912597668189u);
  EXPECT_NEAR(stats->last_photon->time_ps, 7650390672756.0, 1e-1);
  // The overflow arithmetic: 9077 wraps of 210698240 units lie below the last timetag.
  EXPECT_LT(9077ull * 210698240ull, stats->last_photon->time);
}

// Read a real file, write its records with our writer, read again: identical records and values.
TEST(PtuWriter, RewritesRealRecordsExactly) {
  UMBRA_REQUIRE_SHARED_DATA(kHydraT3);
  auto in = PtuReader::Open(SharedDataPath(kHydraT3));
  ASSERT_TRUE(in.ok());
  const auto records = ReadAll(**in);
  TempDir dir;
  const std::string out = dir.file("copy.ptu");
  {
    auto w = PtuWriter::Create(out, (*in)->info().header);
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    for (size_t i = 0; i < records.size(); i += 10000) {
      ASSERT_TRUE(
          (*w)->Append(std::span(records).subspan(i, std::min<size_t>(10000, records.size() - i))).ok());
    }
    EXPECT_EQ(umbra::testing::ListDir(dir.path()).size(), 1u);  // only the temporary so far
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto back = PtuReader::Open(out);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ((*back)->info().num_records, records.size());
  EXPECT_EQ((*back)->info().format.code, 0x01010304u);
  EXPECT_EQ((*back)->info().global_resolution_s, (*in)->info().global_resolution_s);
  EXPECT_EQ((*back)->info().data_offset % 8, 0u);
  EXPECT_EQ(ReadAll(**back), records);
  EXPECT_EQ(umbra::testing::ListDir(dir.path()), std::vector<std::string>{"copy.ptu"});
}

TEST(PtuWriter, AbandonedWriterLeavesNothing) {
  TempDir dir;
  {
    auto w = PtuWriter::Create(dir.file("x.ptu"),
                               MakePtuHeader(*tttr::FindRecordFormat(tttr::kGenericT3), 1e-7, 5e-12, 1e7));
    ASSERT_TRUE(w.ok());
    const std::uint32_t r[2] = {1, 2};
    ASSERT_TRUE((*w)->Append(r).ok());
  }
  EXPECT_TRUE(umbra::testing::ListDir(dir.path()).empty());
}

// A checkpointed writer (a scan's raw output) leaves a complete file after every Append, kept when the
// writer is abandoned; resuming cuts off the records of an unfinished point and continues the same file.
TEST(PtuWriter, CheckpointedFileIsCompleteAfterEveryAppendAndResumes) {
  TempDir dir;
  const std::string path = dir.file("scan.ptu");
  const auto format = *tttr::FindRecordFormat(tttr::kGenericT3);
  const std::vector<std::uint32_t> first = {0x10000001, 0x10000002, 0x10000003};
  const std::vector<std::uint32_t> second = {0x10000004, 0x10000005};
  {
    auto w = PtuWriter::CreateCheckpointed(path, MakePtuHeader(format, 1e-7, 5e-12, 1e7));
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    auto empty = PtuReader::Open(path);
    ASSERT_TRUE(empty.ok()) << empty.status().ToString();
    EXPECT_EQ((*empty)->info().num_records, 0u);
    ASSERT_TRUE((*w)->Append(first).ok());
    auto one = PtuReader::Open(path);
    ASSERT_TRUE(one.ok()) << one.status().ToString();
    EXPECT_EQ(ReadAll(**one), first);
  }  // abandoned, as by a killed scan: the file stays
  auto kept = PtuReader::Open(path);
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  EXPECT_EQ(ReadAll(**kept), first);
  EXPECT_EQ(umbra::testing::ListDir(dir.path()), std::vector<std::string>{"scan.ptu"});

  // Killed while the next point's records were being written: bytes beyond the record count.
  WriteBytes(path, ReadBytes(path) + std::string("\x07\x00\x00\x10\x08\x00", 6));
  EXPECT_FALSE(PtuReader::Open(path).ok());
  {
    auto w = PtuWriter::ResumeCheckpointed(path, first.size(), tttr::kGenericT3);
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    EXPECT_EQ((*w)->records_written(), first.size());
    ASSERT_TRUE((*w)->Append(second).ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto both = PtuReader::Open(path);
  ASSERT_TRUE(both.ok()) << both.status().ToString();
  std::vector<std::uint32_t> expected = first;
  expected.insert(expected.end(), second.begin(), second.end());
  EXPECT_EQ(ReadAll(**both), expected);
}

TEST(PtuWriter, CheckpointedRefusesWhatCannotBeContinued) {
  TempDir dir;
  const std::string path = dir.file("scan.ptu");
  const auto format = *tttr::FindRecordFormat(tttr::kGenericT3);
  {
    auto w = PtuWriter::CreateCheckpointed(path, MakePtuHeader(format, 1e-7, 5e-12, 1e7));
    ASSERT_TRUE(w.ok());
    const std::uint32_t r[2] = {0x10000001, 0x10000002};
    ASSERT_TRUE((*w)->Append(r).ok());
  }
  auto exists = PtuWriter::CreateCheckpointed(path, MakePtuHeader(format, 1e-7, 5e-12, 1e7));
  ASSERT_FALSE(exists.ok());
  EXPECT_NE(exists.status().message().find("already exists"), std::string::npos);
  auto too_few = PtuWriter::ResumeCheckpointed(path, 3, tttr::kGenericT3);
  ASSERT_FALSE(too_few.ok());
  EXPECT_NE(too_few.status().message().find("holds 2 records"), std::string::npos)
      << too_few.status().message();
  auto other_type = PtuWriter::ResumeCheckpointed(path, 2, tttr::kHydraHarpV2T3);
  ASSERT_FALSE(other_type.ok());
  EXPECT_NE(other_type.status().message().find(path), std::string::npos);
  auto missing = PtuWriter::ResumeCheckpointed(dir.file("none.ptu"), 0, tttr::kGenericT3);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("none.ptu"), std::string::npos);
}

// The writer's header follows the layout PicoQuant's demo readers parse: magic, version, 48-byte tags,
// the tags they look up, Header_End last, then the records.
TEST(PtuWriter, HeaderHasWhatTheDemoReadersNeed) {
  TempDir dir;
  const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  const auto records = testing::Encode(f, {testing::Photon(3000, 1, 17), testing::Marker(5000, 2)});
  testing::WriteTestPtu(dir.file("d.ptu"), tttr::kHydraHarpV2T3, records);
  const std::string b = ReadBytes(dir.file("d.ptu"));
  ASSERT_EQ(b.substr(0, 8), std::string("PQTTTR\0\0", 8));
  ASSERT_EQ(b.substr(8, 6), "1.0.00");
  size_t off = 16;
  std::map<std::string, std::int64_t> ints;
  std::map<std::string, std::string> texts;
  std::string last;
  while (off + 48 <= b.size()) {
    const std::string ident(b.c_str() + off);
    std::uint32_t type;
    std::int64_t value;
    std::memcpy(&type, b.data() + off + 36, 4);
    std::memcpy(&value, b.data() + off + 40, 8);
    off += 48;
    if (type == 0x10000008) ints[ident] = value;
    if (type == 0x4001FFFF) texts[ident] = std::string(b.c_str() + off);
    if (type == 0x2001FFFF || type == 0x4001FFFF || type == 0x4002FFFF || type == 0xFFFFFFFF) off += value;
    last = ident;
    if (ident == "Header_End") break;
  }
  EXPECT_EQ(last, "Header_End");
  EXPECT_EQ(ints["TTResultFormat_TTTRRecType"], 0x01010304);
  EXPECT_EQ(ints["TTResult_NumberOfRecords"], static_cast<std::int64_t>(records.size()));
  EXPECT_EQ(texts["CreatorSW_Name"], "Umbra");
  EXPECT_EQ(texts["CreatorSW_Version"], UmbraVersion());
  EXPECT_EQ(b.size() - off, 4 * records.size());
}

// The helpers behind `umbra info` / `umbra convert` on PTU files, without the CLI.
TEST(PtuHelpers, RecogniseDescribeAndHistogramAFile) {
  TempDir dir;
  const auto f = *tttr::FindRecordFormat(tttr::kGenericT3);
  testing::WriteTestPtu(dir.file("a.ptu"), tttr::kGenericT3,
                        testing::Encode(f, {testing::Photon(5, 1, 2), testing::Photon(9, 1, 3),
                                            testing::Photon(12, 2, 3), testing::Marker(20, 1)}));
  umbra::testing::WriteTextFile(dir.file("not.ptu"), "PQHISTO\0 a PHU, not a photon stream");
  EXPECT_TRUE(IsPtuFile(dir.file("a.ptu")));
  EXPECT_FALSE(IsPtuFile(dir.file("not.ptu")));
  EXPECT_FALSE(IsPtuFile(dir.file("absent.ptu")));

  auto summary = DescribePtu(dir.file("a.ptu"));
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ((*summary)["records"], 4);
  EXPECT_EQ((*summary)["photons"], 3);
  EXPECT_EQ((*summary)["markers"], 1);

  auto capture = PtuToCapture(dir.file("a.ptu"), "");
  ASSERT_TRUE(capture.ok()) << capture.status().ToString();
  EXPECT_EQ(capture->num_measurements(), 1);
  double total = 0;
  for (float v : capture->histograms) total += v;
  EXPECT_EQ(total, 3.0);  // both channels summed, every dtime at the native resolution
  auto no_plan = PtuToCapture(dir.file("a.ptu"), dir.file("missing.json"));
  EXPECT_EQ(no_plan.status().code(), StatusCode::kNotFound);
  EXPECT_NE(no_plan.status().message().find("missing.json"), std::string::npos);
  EXPECT_FALSE(DescribePtu(dir.file("not.ptu")).ok());
}

// Bad files: one clear error naming the file and the byte offset; nothing crashes or allocates wildly.
class BadPtu : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
    std::vector<tttr::Event> ev;
    for (int i = 0; i < 100; ++i)
      ev.push_back(testing::Photon(10ull * i, i % 2, static_cast<std::uint16_t>(i)));
    records_ = testing::Encode(f, ev);
    ASSERT_EQ(records_.size(), 100u);
    testing::WriteTestPtu(dir_.file("good.ptu"), tttr::kHydraHarpV2T3, records_);
    good_ = ReadBytes(dir_.file("good.ptu"));
    header_size_ = good_.size() - 4 * records_.size();
  }
  std::string Error(const std::string& bytes) {
    WriteBytes(dir_.file("bad.ptu"), bytes);
    auto r = PtuReader::Open(dir_.file("bad.ptu"));
    if (r.ok()) {
      auto s = ScanPtu(**r);
      if (s.ok()) return "";
      return s.status().message();
    }
    return r.status().message();
  }
  std::string Patch(std::string b, const std::string& ident, std::int64_t value) {
    const size_t at = b.find(ident);
    std::memcpy(b.data() + at + 40, &value, 8);
    return b;
  }
  TempDir dir_;
  std::vector<std::uint32_t> records_;
  std::string good_;
  size_t header_size_ = 0;
};

TEST_F(BadPtu, GoodFileReads) { EXPECT_EQ(Error(good_), ""); }

TEST_F(BadPtu, TruncatedFile) {
  const std::string e = Error(good_.substr(0, good_.size() - 6));
  EXPECT_NE(e.find("bad.ptu: byte " + std::to_string(header_size_ + 4 * 98) +
                   ": truncated file: record 98 is cut off"),
            std::string::npos)
      << e;
  const std::string e2 = Error(good_.substr(0, good_.size() - 8));
  EXPECT_NE(e2.find("truncated file: the header says 100 records"), std::string::npos) << e2;
  EXPECT_NE(Error(good_.substr(0, 100)).find("truncated header"), std::string::npos);
}

TEST_F(BadPtu, HeaderLiesAboutTheRecordCount) {
  const std::string more = Error(Patch(good_, "TTResult_NumberOfRecords", 1000000000000));
  EXPECT_NE(more.find("the header says 1000000000000 records"), std::string::npos) << more;
  const std::string fewer = Error(Patch(good_, "TTResult_NumberOfRecords", 10));
  EXPECT_NE(fewer.find("byte " + std::to_string(header_size_ + 40) +
                       ": the header says 10 records but 360 more bytes"),
            std::string::npos)
      << fewer;
  EXPECT_NE(Error(Patch(good_, "TTResult_NumberOfRecords", -5)).find("negative"), std::string::npos);
}

TEST_F(BadPtu, UnknownRecordType) {
  const std::string e = Error(Patch(good_, "TTResultFormat_TTTRRecType", 0x00010999));
  EXPECT_NE(e.find("unknown TTTR record type 0x10999"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.ptu: byte "), std::string::npos) << e;
}

TEST_F(BadPtu, GarbageRecords) {
  std::string b = good_;
  const std::uint32_t garbage = 0x80000000u | (40u << 25);  // special record with an undefined channel code
  std::memcpy(b.data() + header_size_ + 4 * 57, &garbage, 4);
  const std::string e = Error(b);
  EXPECT_NE(e.find("bad.ptu: byte " + std::to_string(header_size_ + 4 * 57) + ": record 57: 0x"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("is not a valid HydraHarp V2 T3 record"), std::string::npos) << e;
}

TEST_F(BadPtu, WrongMagicAndPhu) {
  std::string b = good_;
  b[1] = 'X';
  EXPECT_NE(Error(b).find("wrong magic"), std::string::npos);
  EXPECT_NE(Error("").find("too short"), std::string::npos);
  b = good_;
  std::memcpy(b.data(), "PQHISTO", 7);
  EXPECT_NE(Error(b).find("PHU histogram file, not a PTU"), std::string::npos);
}

TEST_F(BadPtu, HugeTagLength) {
  const std::string e = Error(Patch(good_, "File_Comment", std::int64_t{1} << 62));
  EXPECT_NE(e.find("tag 'File_Comment' (AnsiString): length 4611686018427387904 is out of range"),
            std::string::npos)
      << e;
}

TEST_F(BadPtu, MissingFile) {
  auto r = PtuReader::Open(dir_.file("nope.ptu"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("nope.ptu"), std::string::npos);
}

}  // namespace
}  // namespace umbra::acquisition
