// The readers' fuzz entry point (fuzz/readers_fuzz_target.h: PLY, OBJ, sensor model and scan plan JSON, the
// .mat layout check) over a seeded corpus of mutations of good files, in every build; the libFuzzer run
// (fuzz/run_readers_fuzzer.sh) needs clang. A crash, hang, abort (an error not naming the file, an accepted
// value that does not validate) fails the binary.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "tests/acquisition/fuzz/readers_fuzz_target.h"
#include "tests/support/test_support.h"

namespace umbra::acquisition {
namespace {

std::vector<std::string> Seeds() {
  std::vector<std::string> seeds = {
      std::string(1, '\0') +
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 1\n1 0 1\n0 1 1\n3 0 1 "
          "2\n",
      std::string(1, '\1') + "v 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\nf 1 2 3\nf 2 4 3\n",
      std::string(1, '\2') +
          R"({"irf": {"sigma_ps": 30, "tau_ps": 40}, "dark_count_rate_hz": 100, "dead_time_ns": 80,
              "laser_repetition_rate_hz": 1e7, "exposure_s": 0.1, "gain": [1, 2]})",
      std::string(1, '\3') +
          R"({"mode": "nonconfocal", "grid": [3, 2], "laser_grid": [2, 2], "wall_size_m": 0.6, "dwell_s": 0.01,
              "bins": 64, "bin_width_ps": 128, "repeats": 2})"};
  for (const char* name : {"plain.mat", "compressed.mat"})
    seeds.push_back(std::string(1, '\4') + testing::ReadTextFile(std::string(UMBRA_FUZZ_SEEDS) + "/" + name));
  return seeds;
}

TEST(ReadersFuzzReplay, SeedsReadAndMutationsReturn) {
  const std::vector<std::string> seeds = Seeds();
  for (const std::string& s : seeds) {
    const Status st = fuzz::FuzzReaderBytes(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
    EXPECT_TRUE(st.ok()) << int(s[0]) << ": " << st.message();
  }
  std::mt19937_64 rng(2026);
  int refused = 0;
  for (int i = 0; i < 6000; ++i) {
    std::string b = seeds[i % seeds.size()];
    for (int k = 0; k < 1 + static_cast<int>(rng() % 4) && b.size() > 1; ++k) {
      const size_t at = 1 + rng() % (b.size() - 1);
      switch (rng() % 4) {
        case 0:
          b[at] = static_cast<char>(rng());
          break;
        case 1:
          b.resize(at);
          break;
        case 2:
          if (at + 4 <= b.size()) {
            const std::uint32_t v = (rng() % 2) ? 0xFFFFFFFFu : 0x7FFFFFFFu;
            std::memcpy(b.data() + at, &v, 4);
          }
          break;
        default:
          b.insert(at, b.substr(rng() % b.size(), rng() % 16));
      }
    }
    if (!fuzz::FuzzReaderBytes(reinterpret_cast<const std::uint8_t*>(b.data()), b.size()).ok()) ++refused;
  }
  EXPECT_GT(refused, 1000);
}

}  // namespace
}  // namespace umbra::acquisition
