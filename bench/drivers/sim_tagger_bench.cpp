// Throughput of the simulated time tagger (records generated per second of CPU time, speed=max), with a
// decode pass over the same records (core/tttr) as the baseline a consumer pays anyway. Prints the figures.
#include <chrono>
#include <cstdio>
#include <vector>

#include "core/tttr/event_codec.h"
#include "drivers/registry.h"

using namespace umbra;
using namespace umbra::drivers;

int main(int argc, char** argv) {
  const double signal = argc > 1 ? std::atof(argv[1]) : 0.2;
  const std::string conn = "sim:scene=builtin:T,seed=1,signal_per_pulse=" + std::to_string(signal);
  auto ctx = MakeDeviceContext(conn);
  auto tagger = ctx.ok() ? OpenTagger(conn, *ctx) : Result<std::unique_ptr<TimeTagger>>(ctx.status());
  auto galvo =
      ctx.ok() ? OpenGalvo("sim,settle_ms=0.2", *ctx) : Result<std::unique_ptr<GalvoScanner>>(ctx.status());
  if (!tagger.ok() || !galvo.ok()) {
    std::fprintf(stderr, "%s\n", (!tagger.ok() ? tagger.status() : galvo.status()).ToString().c_str());
    return 1;
  }
  (void)(*tagger)->Start();
  std::vector<uint32_t> records;
  const int points = 16;
  const double dwell_s = 0.05;  // 5e5 pulses per point
  size_t total_records = 0, photons = 0;
  double generate_s = 0, decode_s = 0;
  tttr::EventDecoder decoder(*tttr::FindRecordFormat((*tagger)->record_type()));
  for (int i = 0; i < points; ++i) {
    (void)(*galvo)->MoveToWallPoint({-0.3 + 0.04 * i, 0.1, 0.0});
    (void)(*galvo)->EmitMarker(1);
    ctx->clock->SleepFor(dwell_s);
    records.clear();
    const auto t0 = std::chrono::steady_clock::now();
    if (Status s = (*tagger)->ReadRecords(&records); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.ToString().c_str());
      return 1;
    }
    const auto t1 = std::chrono::steady_clock::now();
    decoder.Decode(records, [&](const tttr::Event& e) { photons += e.kind == tttr::RecordKind::kPhoton; });
    const auto t2 = std::chrono::steady_clock::now();
    generate_s += std::chrono::duration<double>(t1 - t0).count();
    decode_s += std::chrono::duration<double>(t2 - t1).count();
    total_records += records.size();
  }
  std::printf("sim tagger: %d points x %.0f pulses, signal %.3g photons/pulse\n", points, dwell_s * 1e7,
              signal);
  std::printf("  photons: %zu  records: %zu\n", photons, total_records);
  std::printf("  generate (render + sample + encode): %.3f s = %.3g photons/s\n", generate_s,
              photons / generate_s);
  std::printf("  decode baseline:                     %.3f s = %.3g photons/s\n", decode_s,
              photons / decode_s);
  std::printf("  ratio generate / decode time: %.2f\n", generate_s / decode_s);
  return 0;
}
