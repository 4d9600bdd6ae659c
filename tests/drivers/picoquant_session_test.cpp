// The dlopen PicoQuant driver carrying a real scene's photons: the stub vendor library serves the simulated
// tagger's stream (UMBRA_PQSTUB_SIM), a scan runs through acquisition's RunScanSession (in process) and
// through `umbra acquire --tagger picoquant:mhlib?lib=STUB`, and the peak of every histogram is at the
// scene's time of flight.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>

#include "acquisition/scan_session.h"
#include "core/capture_io.h"
#include "core/tttr/record_format.h"
#include "core/units.h"
#include "drivers/registry.h"
#include "tests/support/test_support.h"

namespace umbra::drivers {
namespace {

// A plate 0.5 m in front of the wall; the stub's beam stays at the wall centre, so every point's first
// bounce is at 2 x 0.5 m (the simulated stream's time axis starts when light leaves the wall).
constexpr double kDepthM = 0.5;
constexpr double kBinPs = 80;  // MultiHarp 150 base resolution in the stub

class StubServesSimulation : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("UMBRA_PQSTUB_SIM", "scene=builtin:plate,depth_m=0.5,size_m=0.4,seed=5,signal_per_pulse=0.1", 1);
  }
  void TearDown() override { unsetenv("UMBRA_PQSTUB_SIM"); }
};

int ExpectedPeakBin() { return int(std::floor(SecondsToPicoseconds(MetresToSeconds(2 * kDepthM)) / kBinPs)); }

acquisition::ScanPlan Plan() {
  acquisition::ScanPlan plan;
  plan.mode = acquisition::ScanMode::kConfocal;
  plan.grid = {2, 2};
  plan.wall_size_m = 0.2;
  plan.dwell_s = 0.005;  // 5e4 pulses, ~5e3 photons
  plan.bins = 96;
  plan.bin_width_ps = kBinPs;
  return plan;
}

void ExpectPeaksAtTimeOfFlight(const Capture& capture) {
  ASSERT_EQ(capture.num_measurements(), 4);
  for (int m = 0; m < capture.num_measurements(); ++m) {
    const auto h = capture.histogram(m);
    const int peak = int(std::max_element(h.begin(), h.end()) - h.begin());
    EXPECT_NEAR(peak, ExpectedPeakBin(), 1) << "measurement " << m;
    EXPECT_GT(h[peak], 100.0f);
  }
}

TEST_F(StubServesSimulation, ScanSessionThroughTheVendorLibraryPathFindsThePlate) {
  umbra::testing::TempDir dir;
  DeviceContext ctx;
  auto tagger = OpenTagger(std::string("picoquant:mhlib?lib=") + UMBRA_PICOQUANT_STUB, ctx);
  ASSERT_TRUE(tagger.ok()) << tagger.status().ToString();
  ASSERT_TRUE((*tagger)->Configure(TaggerConfig{}).ok());
  auto galvo = OpenGalvo("sim,settle_ms=0", ctx);
  ASSERT_TRUE(galvo.ok()) << galvo.status().ToString();
  acquisition::ScanSessionOptions options;
  options.out_path = dir.file("pq.h5");
  options.time_includes_wall_legs = false;
  auto summary = acquisition::RunScanSession(**galvo, **tagger, Plan(), options, *ctx.GetClock());
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_TRUE(summary->complete);
  EXPECT_GT(summary->photons, 4u * 1000u);
  auto capture = ReadCapture(options.out_path);
  ASSERT_TRUE(capture.ok()) << capture.status().ToString();
  EXPECT_EQ(capture->provenance["acquisition"]["record_type"], tttr::RecordTypeHex(tttr::kGenericT3));
  ExpectPeaksAtTimeOfFlight(*capture);
}

TEST_F(StubServesSimulation, AcquireCliLoadsTheStubThroughTheLibKey) {
  umbra::testing::TempDir dir;
  umbra::testing::WriteTextFile(dir.file("plan.json"), Plan().ToJson().dump());
  const auto r =
      umbra::testing::RunUmbra({"acquire", "--quiet", "--scanner", "sim,settle_ms=0", "--tagger",
                                std::string("picoquant:mhlib?lib=") + UMBRA_PICOQUANT_STUB, "--plan",
                                dir.file("plan.json"), "--out", dir.file("cli.h5"), "--time-origin", "wall"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto capture = ReadCapture(dir.file("cli.h5"));
  ASSERT_TRUE(capture.ok()) << capture.status().ToString();
  EXPECT_FALSE(capture->time.includes_wall_legs);
  ExpectPeaksAtTimeOfFlight(*capture);
}

}  // namespace
}  // namespace umbra::drivers
