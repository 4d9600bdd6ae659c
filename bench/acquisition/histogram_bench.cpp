// Decode + histogram throughput of the streaming T3 histogrammer on one core, reading a PTU file that sits
// in the page cache, against a plain memcpy of the same bytes measured in the same run.
//   histogram_bench [--records N] [--repeats R] [--photons-per-point P] [--bins B] [--file PATH.ptu]
// Default: a synthetic HydraHarp V2 T3 scan (1 detector, decay-shaped dtime, counted overflows, a marker
// starting each scan point every 131072 photons: 256 points, as an NLOS grid point collects 1e5..1e6
// photons) of 32 Mi records written to the temp folder, histogrammed into 4096 bins of 64 ps; with --file,
// that file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "acquisition/ptu_file.h"
#include "acquisition/t2_histogrammer.h"
#include "acquisition/t3_histogrammer.h"
#include "core/tttr/event_codec.h"

namespace {

using namespace umbra;
using namespace umbra::acquisition;
// CPU time of this thread: on a shared machine it measures what one core does, not how often the
// scheduler lets us run (wall times are printed too).
struct Clock {
  struct time_point {
    double cpu, wall;
  };
  static time_point now() {
    timespec c{}, w{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c);
    clock_gettime(CLOCK_MONOTONIC, &w);
    return {c.tv_sec + 1e-9 * c.tv_nsec, w.tv_sec + 1e-9 * w.tv_nsec};
  }
};
double last_wall = 0;
double Seconds(Clock::time_point a, Clock::time_point b) {
  last_wall = b.wall - a.wall;
  return b.cpu - a.cpu;
}

std::string WriteSynthetic(std::uint64_t n, std::uint64_t photons_per_point) {
  const tttr::RecordFormat f = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  std::mt19937_64 rng(1);
  std::exponential_distribution<double> decay(1.0 / 40.0);  // ~2.5 ns at 64 ps
  std::exponential_distribution<double> gap(1.0 / 300.0);   // mean 300 sync periods between photons
  tttr::EventEncoder enc(f);
  std::vector<std::uint32_t> records;
  records.reserve(n + n / 64);
  std::uint64_t t = 0;
  std::uint64_t photons = 0;
  while (records.size() < n) {
    t += 1 + static_cast<std::uint64_t>(gap(rng));
    tttr::Event e;
    if (photons % photons_per_point == 0) {
      e.kind = tttr::RecordKind::kMarker;
      e.markers = 1;
    } else {
      e.channel = 1;
      e.dtime = static_cast<std::uint16_t>(std::min(3000.0, 200 + decay(rng)));
    }
    e.time = t;
    ++photons;
    if (!enc.Append(e, &records).ok()) std::abort();
  }
  records.resize(n);
  const std::string path = (std::filesystem::temp_directory_path() / "umbra_histogram_bench.ptu").string();
  if (!WritePtuFile(path, MakePtuHeader(f, 100e-9, 64e-12, 1e7), records).ok()) std::abort();
  return path;
}

struct Run {
  double seconds = 1e30;  // best thread CPU time
  double wall = 1e30;     // best wall time
  std::uint64_t counted = 0;
  void Keep(double cpu) {
    seconds = std::min(seconds, cpu);
    wall = std::min(wall, last_wall);
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t n = 32ull << 20;
  int repeats = 5;
  std::uint64_t photons_per_point = 131072;
  int bins = 4096;
  std::string file;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--records") n = std::strtoull(argv[i + 1], nullptr, 10);
    if (a == "--repeats") repeats = std::atoi(argv[i + 1]);
    if (a == "--file") file = argv[i + 1];
    if (a == "--photons-per-point") photons_per_point = std::strtoull(argv[i + 1], nullptr, 10);
    if (a == "--bins") bins = std::atoi(argv[i + 1]);
  }
  const bool synthetic = file.empty();
  if (synthetic) file = WriteSynthetic(n, photons_per_point);
  auto opened = PtuReader::Open(file);
  if (!opened.ok()) {
    std::fprintf(stderr, "%s\n", opened.status().ToString().c_str());
    return 1;
  }
  PtuReader& reader = **opened;
  const PtuInfo info = reader.info();
  n = info.num_records;
  const size_t chunk = 1 << 18;  // 1 MiB of records per read
  std::vector<std::uint32_t> buffer(chunk);

  // Warm the page cache and keep a copy for the memcpy reference.
  std::vector<std::uint32_t> all(n);
  for (size_t at = 0; at < n;)
    at += *reader.Read(std::span(all).subspan(at, std::min<size_t>(chunk, n - at)));

  Run copy, read_only, hist_file, hist_mem;
  // Every record read from the file through the buffer and fed to `histogrammer` (T3: and finished), timed
  // into hist_file.
  auto histogram_file = [&](auto& histogrammer) {
    if (!reader.Rewind().ok()) return false;
    const auto t0 = Clock::now();
    for (size_t got = 0; (got = *reader.Read(buffer)) > 0;)
      if (!histogrammer.Feed(std::span<const std::uint32_t>(buffer.data(), got)).ok()) return false;
    if constexpr (requires { histogrammer.Finish(); }) histogrammer.Finish();
    hist_file.Keep(Seconds(t0, Clock::now()));
    hist_file.counted = histogrammer.summary().counted;
    return true;
  };
  std::int64_t points = 1;
  for (int r = 0; r < repeats; ++r) {
    // memcpy of the same bytes through the same 1 MiB buffer.
    auto t0 = Clock::now();
    for (size_t at = 0; at < n; at += chunk) {
      std::memcpy(buffer.data(), all.data() + at, std::min<size_t>(chunk, n - at) * 4);
      asm volatile("" : : "r"(buffer.data()) : "memory");
    }
    copy.Keep(Seconds(t0, Clock::now()));

    // read() from the page cache only.
    if (!reader.Rewind().ok()) return 1;
    t0 = Clock::now();
    while (*reader.Read(buffer) > 0) {
    }
    read_only.Keep(Seconds(t0, Clock::now()));

    if (info.is_t3()) {
      T3HistogramOptions o;
      o.bins = bins;
      if (synthetic) {  // the scan: detector channel 1, a point per marker
        o.channels = {1};
        o.points.delimiter = PointDelimiter::kMarker;
      }  // a given file: all channels summed, one point
      // File -> histograms, as `umbra convert` does it.
      auto h = T3Histogrammer::Create(info.format, info.global_resolution_s, info.resolution_s, o);
      if (!histogram_file(*h)) return 1;
      // Memory -> histograms (the device-stream case: records already in RAM).
      auto m = T3Histogrammer::Create(info.format, info.global_resolution_s, info.resolution_s, o);
      t0 = Clock::now();
      for (size_t at = 0; at < n; at += chunk) {
        if (!m->Feed(std::span<const std::uint32_t>(all.data() + at, std::min<size_t>(chunk, n - at))).ok())
          return 1;
      }
      m->Finish();
      hist_mem.Keep(Seconds(t0, Clock::now()));
      hist_mem.counted = m->summary().counted;
      points = m->finished_points();
    } else {
      T2HistogramOptions o;
      o.bins = 4096;
      auto h = T2Histogrammer::Create(info.format, info.global_resolution_s, o);
      if (!histogram_file(*h)) return 1;
      hist_mem = hist_file;
    }
  }
  const double bytes = 4.0 * static_cast<double>(n);
  std::printf("file: %s (%s, %s)\n", file.c_str(), info.format.name, synthetic ? "synthetic" : "given");
  std::printf("records: %llu (%.1f MiB), best of %d runs, one core\n", static_cast<unsigned long long>(n),
              bytes / (1 << 20), repeats);
  std::printf("(CPU time of the thread; wall time in brackets)\n");
  std::printf("memcpy of the same bytes       : %8.3f ms [%8.3f]  %6.2f GB/s  = %.3g records/s\n",
              copy.seconds * 1e3, copy.wall * 1e3, bytes / copy.seconds / 1e9, n / copy.seconds);
  std::printf("read() from the page cache     : %8.3f ms [%8.3f]  %6.2f GB/s  = %.3g records/s\n",
              read_only.seconds * 1e3, read_only.wall * 1e3, bytes / read_only.seconds / 1e9,
              n / read_only.seconds);
  std::printf("decode + histogram, from file  : %8.3f ms [%8.3f]  %.3g records/s  (%.2fx the memcpy time)\n",
              hist_file.seconds * 1e3, hist_file.wall * 1e3, n / hist_file.seconds,
              hist_file.seconds / copy.seconds);
  std::printf("decode + histogram, from memory: %8.3f ms [%8.3f]  %.3g records/s  (%.2fx the memcpy time)\n",
              hist_mem.seconds * 1e3, hist_mem.wall * 1e3, n / hist_mem.seconds,
              hist_mem.seconds / copy.seconds);
  std::printf("photons histogrammed: %llu into %lld points x %d bins\n",
              static_cast<unsigned long long>(hist_file.counted), static_cast<long long>(points), bins);
  std::printf("target >= 5e8 records/s from file: %s\n", n / hist_file.seconds >= 5e8 ? "met" : "NOT met");
  if (synthetic) std::filesystem::remove(file);
  return 0;
}
