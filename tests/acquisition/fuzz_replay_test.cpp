// The fuzz entry point run over deterministic mutations of real recordings and of synthetic files of every
// record type, in every build (the libFuzzer run needs clang; see fuzz/run_ptu_fuzzer.sh).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <random>

#include "acquisition/ptu_file.h"
#include "acquisition/ptu_header.h"
#include "tests/acquisition/fuzz/ptu_fuzz_target.h"
#include "tests/acquisition/ptu_test_util.h"
#include "tests/support/test_support.h"

namespace umbra::acquisition {
namespace {

// A valid PTU: `header` with the record count set, then `records`.
std::string Ptu(TaggedHeader header, const std::vector<std::uint32_t>& records) {
  header.Set(Tag::Int(kTagNumRecords, static_cast<std::int64_t>(records.size())));
  std::string b = *SerializeTaggedHeader(header);
  b.append(reinterpret_cast<const char*>(records.data()), records.size() * 4);
  return b;
}

std::vector<std::string> Seeds() {
  std::vector<std::string> seeds;
  for (const char* name : {"picoquant/hydraharp_v2_t3.ptu", "picoquant/picoharp300_t2.ptu"}) {
    const std::string path = umbra::testing::SharedDataPath(name);
    if (path.empty()) continue;
    auto r = PtuReader::Open(path);
    EXPECT_TRUE(r.ok());
    std::vector<std::uint32_t> records(4000);
    records.resize(*(*r)->Read(records));
    seeds.push_back(Ptu((*r)->info().header, records));
  }
  for (const tttr::RecordFormat& f : tttr::KnownRecordFormats()) {
    std::vector<tttr::Event> ev;
    std::mt19937 rng(f.code);
    std::uint64_t t = 0;
    for (int i = 0; i < 300; ++i) {
      t += rng() % (f.wrap_period * 2);
      if (i % 10 == 0) {
        ev.push_back(testing::Marker(f.layout == tttr::RecordLayout::kPicoHarpT2 ? (t | 1) : t, 1));
        t |= 1;
      } else {
        const int ch = f.layout == tttr::RecordLayout::kHydraHarpT2 ? 1 + i % 3 : 1 + i % 2;
        ev.push_back(
            testing::Photon(t, ch, static_cast<std::uint16_t>(i % 3000 % (tttr::MaxDtime(f.layout) + 1))));
      }
    }
    seeds.push_back(Ptu(MakePtuHeader(f, 1e-7, 1e-11, 1e7), testing::Encode(f, ev)));
  }
  return seeds;
}

std::string Mutate(std::string b, std::mt19937_64& rng) {
  const int n = 1 + static_cast<int>(rng() % 6);
  for (int i = 0; i < n && !b.empty(); ++i) {
    const size_t at = rng() % b.size();
    switch (rng() % 6) {
      case 0:
        b[at] = static_cast<char>(b[at] ^ (1 << (rng() % 8)));
        break;
      case 1:
        b.resize(at);
        break;
      case 2: {  // an 8-byte value inside the header: lengths, counts, resolutions
        const std::uint64_t v = (rng() % 2) ? rng() : (rng() % 64);
        if (at + 8 <= b.size()) std::memcpy(b.data() + at, &v, 8);
        break;
      }
      case 3:
        b.insert(at, std::string(1 + rng() % 9, static_cast<char>(rng())));
        break;
      case 4:
        b.erase(at, std::min<size_t>(b.size() - at, 1 + rng() % 64));
        break;
      default: {  // a random 32-bit record past the header
        const std::uint32_t r = static_cast<std::uint32_t>(rng());
        if (at + 4 <= b.size()) std::memcpy(b.data() + at, &r, 4);
        break;
      }
    }
  }
  return b;
}

TEST(FuzzReplay, SeedsAreReadable) {
  for (const std::string& s : Seeds()) {
    const Status st = fuzz::FuzzPtuBytes(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
    EXPECT_TRUE(st.ok()) << st.ToString();
  }
}

TEST(FuzzReplay, MutatedInputsFailCleanly) {
  const std::vector<std::string> seeds = Seeds();
  ASSERT_GE(seeds.size(), tttr::KnownRecordFormats().size());
  std::mt19937_64 rng(2026);
  int errors = 0;
  for (int i = 0; i < 4000; ++i) {
    const std::string input = Mutate(seeds[static_cast<size_t>(i) % seeds.size()], rng);
    const Status st = fuzz::FuzzPtuBytes(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
    if (st.ok()) continue;
    ++errors;
    // Every error names the file, or the record and its index (the histogrammers).
    const std::string& m = st.message();
    ASSERT_TRUE(m.find("fuzz.ptu") != std::string::npos || m.find("record ") != std::string::npos) << m;
  }
  EXPECT_GT(errors, 1000);
}

}  // namespace
}  // namespace umbra::acquisition
