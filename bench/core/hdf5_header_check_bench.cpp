// What the HDF5 header check costs (core/internal/hdf5_header_check.h, issues 16 and 18): its time alone,
// with the checker executable spawned and in a forked child (the readers fork in a small process and spawn
// above 256 MiB resident in small pages), and ReadCapture's (one check: the format detection's open checks,
// the read's finds the file unchanged) on native captures of three sizes, in a small process and with 1 GiB
// resident in 4 KiB pages (fork copies their page tables). Each timed call first touches another file so
// that the check runs.
// Usage: hdf5_header_check_bench [REPEATS]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/capture_io.h"
#include "core/internal/hdf5_header_check.h"
#include "core/internal/hdf5_header_read.h"
#include "core/median.h"

namespace {

using Clock = std::chrono::steady_clock;

// The median of `repeats` timings of f, each after an untimed call of `before`.
double MedianMs(int repeats, const std::function<void()>& before, const std::function<void()>& f) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    before();
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return umbra::Median(ms);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace umbra;
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 21;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "umbra-header-check-bench";
  std::filesystem::create_directories(dir);
  const std::string checker = h5::CheckerPath();
  if (checker.empty()) {
    std::fprintf(stderr,
                 "hdf5_header_check_bench: no umbra-hdf5-check executable (build umbra_hdf5_check)\n");
    return 1;
  }
  std::vector<char> resident;
  for (const bool big_process : {false, true}) {
    if (big_process) resident.assign(size_t{1} << 30, 1);
    for (const int side : {4, 32, 64}) {
      const std::string path = (dir / ("c" + std::to_string(side) + ".h5")).string();
      Capture c =
          Capture::Zeros(ScanGeometry::ConfocalGrid({side, side}, 1.0), TimeAxis{2048, 16e-12, 0.0, false});
      for (size_t i = 0; i < c.histograms.size(); ++i) c.histograms[i] = static_cast<float>(i % 7);
      if (!WriteCapture(c, path).ok()) return 1;
      const std::string other = (dir / "other.h5").string();
      if (!WriteCapture(c, other).ok()) return 1;
      auto check_other = [&] {  // untimed: the next check of `path` is not skipped
        if (!h5::CheckHeadersInChild(other).ok()) std::abort();
      };
      const double spawned = MedianMs(repeats, check_other, [&] {
        if (!h5::CheckInSpawnedChild(checker, path, 30).ok()) std::abort();
      });
      const double forked = MedianMs(repeats, check_other, [&] {
        if (!h5::CheckInChild(path, 30, h5::ReadAllHeaders).ok()) std::abort();
      });
      const bool spawns = h5::ChildStartFor(h5::SmallPageResidentBytes()) == h5::ChildStart::kSpawned;
      const double read = MedianMs(repeats, check_other, [&] {
        if (!ReadCapture(path).ok()) std::abort();
      });
      std::printf(
          "%s  %2dx%-2d x 2048 (%6.1f MB): check spawned %6.2f ms, forked %6.2f ms; ReadCapture %8.2f ms "
          "(its check, %s = %4.1f%%)\n",
          big_process ? "1 GiB resident" : "small process ", side, side,
          std::filesystem::file_size(path) / 1e6, spawned, forked, read, spawns ? "spawned" : "forked",
          100 * (spawns ? spawned : forked) / read);
    }
  }
  std::filesystem::remove_all(dir);
  return resident.empty() ? 1 : 0;
}
