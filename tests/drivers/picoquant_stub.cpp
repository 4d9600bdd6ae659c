// A stand-in for PicoQuant's mhlib / hhlib / phlib, built as a shared library in the tests: it exports the
// functions of the vendor headers (MH_*, HH_*, PH_*) that the dlopen driver calls, logs every call, and
// serves a deterministic TTTR stream in each family's record layout. PQStub_* lets the test inspect it.
// With UMBRA_PQSTUB_SIM set at OpenDevice (the settings of a `sim:` tagger, e.g.
// "scene=builtin:plate,seed=1,signal_per_pulse=0.1"), MultiHarp / HydraHarp serve the simulated tagger's
// stream instead (drivers/sim/sim_tagger.h, generic layout, resolution = the family's base resolution), with
// its beam held at `wall_x`, `wall_y` (UMBRA_PQSTUB_WALL="x,y", default the wall centre) and 1 ms of
// stream per FIFO read: the vendor-library path then carries a real scene's photons.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "drivers/registry.h"

namespace {

enum Family { kMH, kHH, kPH };

struct Stub {
  std::string log;
  bool open = false;
  int mode = 0;
  int sync_div = 1;
  int binning = 0;
  int served = 0;
  int total = 1024;
  int fifo_full = 0;
  int sync_rate = 10000000;
};
Stub g_stub;

// The simulated device behind the stub (UMBRA_PQSTUB_SIM).
struct SimDevice {
  umbra::drivers::DeviceContext context;
  std::unique_ptr<umbra::drivers::TimeTagger> tagger;
  std::unique_ptr<umbra::drivers::GalvoScanner> galvo;
  std::vector<unsigned> queue;
  size_t head = 0;
};
std::unique_ptr<SimDevice> g_sim;

int SimFail(const umbra::Status& s) {
  std::fprintf(stderr, "picoquant stub: %s\n", s.ToString().c_str());
  g_sim.reset();
  return -1;
}

// Opens the simulated device when UMBRA_PQSTUB_SIM asks for one (0: none asked or opened, -1: failed).
int OpenSim(double base_resolution_ps) {
  g_sim.reset();
  const char* settings = std::getenv("UMBRA_PQSTUB_SIM");
  if (!settings) return 0;
  const std::string conn =
      std::string("sim:") + settings + ",speed=max,resolution_ps=" + std::to_string(base_resolution_ps);
  double x = 0, y = 0;
  if (const char* wall = std::getenv("UMBRA_PQSTUB_WALL"); wall && std::sscanf(wall, "%lf,%lf", &x, &y) != 2)
    return SimFail(umbra::InvalidArgumentError("UMBRA_PQSTUB_WALL: expected x,y"));
  g_sim = std::make_unique<SimDevice>();
  auto context = umbra::drivers::MakeDeviceContext(conn);
  if (!context.ok()) return SimFail(context.status());
  g_sim->context = *context;
  auto tagger = umbra::drivers::OpenTagger(conn, g_sim->context);
  if (!tagger.ok()) return SimFail(tagger.status());
  auto galvo = umbra::drivers::OpenGalvo("sim,settle_ms=0", g_sim->context);
  if (!galvo.ok()) return SimFail(galvo.status());
  g_sim->tagger = std::move(*tagger);
  g_sim->galvo = std::move(*galvo);
  if (auto s = g_sim->galvo->MoveToWallPoint({x, y, 0.0}); !s.ok()) return SimFail(s);
  return 0;
}

int StartSim() {
  if (!g_sim) return 0;
  umbra::drivers::TaggerConfig config;
  config.mode = g_stub.mode == 2 ? umbra::drivers::TaggerMode::kT2 : umbra::drivers::TaggerMode::kT3;
  config.sync_divider = g_stub.sync_div;
  config.binning = g_stub.binning;
  if (auto s = g_sim->tagger->Configure(config); !s.ok()) return SimFail(s);
  g_sim->queue.clear();
  g_sim->head = 0;
  if (auto s = g_sim->tagger->Start(); !s.ok()) return SimFail(s);
  return 0;
}

// Up to `count` records of the simulated stream, generating 1 ms more when the queue is empty.
int ReadSim(unsigned* buffer, int count, int* nactual) {
  if (g_sim->head == g_sim->queue.size()) {
    g_sim->queue.clear();
    g_sim->head = 0;
    g_sim->context.GetClock()->SleepFor(1e-3);
    if (auto s = g_sim->tagger->ReadRecords(&g_sim->queue); !s.ok()) return SimFail(s);
  }
  const size_t n = std::min(size_t(count), g_sim->queue.size() - g_sim->head);
  std::copy_n(g_sim->queue.begin() + long(g_sim->head), n, buffer);
  g_sim->head += n;
  *nactual = int(n);
  return 0;
}

void Log(const char* prefix, const std::string& call) { g_stub.log += std::string(prefix) + call + ";"; }

// The i-th record of the stream: every 16th is an overflow, the rest photons on channel field 1 / 0.
unsigned Record(Family f, int i) {
  const unsigned nsync = unsigned(i % 16) * 3;
  const unsigned dtime = unsigned(i * 37) % 2048;
  const bool overflow = i % 16 == 15;
  switch (f) {
    case kPH:  // channel:4 dtime:12 nsync:16; channel 15 + dtime 0 = overflow
      return overflow ? 0xF0000000u : (1u << 28) | (dtime << 16) | nsync;
    default:  // generic / HydraHarp V2 T3: special:1 channel:6 dtime:15 nsync:10
      return overflow ? 0xFE000001u : (dtime << 10) | nsync;
  }
}

int ReadFiFo(Family f, const char* prefix, unsigned* buffer, int count, int* nactual) {
  if (!g_stub.open || g_stub.mode == 0) return -1;
  if (g_sim) {
    if (f == kPH) return -1;  // the simulated stream is in the generic (MultiHarp / HydraHarp) layout
    Log(prefix, "ReadFiFo");
    return ReadSim(buffer, count, nactual);
  }
  const int n = std::min({256, count, g_stub.total - g_stub.served});
  for (int k = 0; k < n; ++k) buffer[k] = Record(f, g_stub.served + k);
  g_stub.served += n;
  *nactual = n;
  Log(prefix, "ReadFiFo");
  return 0;
}

}  // namespace

#define PQ_FAMILY_FUNCTIONS(P, FAM)                                                                      \
  extern "C" int P##GetErrorString(char* text, int code) {                                               \
    std::snprintf(text, 40, "stub error %d", code);                                                      \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##OpenDevice(int dev, char* serial) {                                                  \
    Log(#P, "OpenDevice(" + std::to_string(dev) + ")");                                                  \
    if (dev != 0) return -1;                                                                             \
    std::strcpy(serial, "STUB0001");                                                                     \
    g_stub.open = true;                                                                                  \
    return OpenSim(FAM == kMH ? 80.0 : FAM == kHH ? 1.0 : 4.0);                                          \
  }                                                                                                      \
  extern "C" int P##CloseDevice(int) {                                                                   \
    Log(#P, "CloseDevice");                                                                              \
    g_stub.open = false;                                                                                 \
    g_sim.reset();                                                                                       \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##GetHardwareInfo(int, char* model, char* part, char* version) {                       \
    std::strcpy(model, FAM == kMH ? "MultiHarp 150 4N" : FAM == kHH ? "HydraHarp 400" : "PicoHarp 300"); \
    std::strcpy(part, "930000");                                                                         \
    std::strcpy(version, "1.0");                                                                         \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##GetBaseResolution(int, double* res, int* steps) {                                    \
    *res = FAM == kMH ? 80.0 : FAM == kHH ? 1.0 : 4.0;                                                   \
    *steps = 8;                                                                                          \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##SetSyncDiv(int, int div) {                                                           \
    Log(#P, "SetSyncDiv(" + std::to_string(div) + ")");                                                  \
    g_stub.sync_div = div;                                                                               \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##SetBinning(int, int binning) {                                                       \
    Log(#P, "SetBinning(" + std::to_string(binning) + ")");                                              \
    g_stub.binning = binning;                                                                            \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##SetMarkerEnable(int, int, int, int, int) { return 0; }                               \
  extern "C" int P##StartMeas(int, int tacq) {                                                           \
    Log(#P, "StartMeas");                                                                                \
    return StartSim();                                                                                   \
  }                                                                                                      \
  extern "C" int P##StopMeas(int) {                                                                      \
    Log(#P, "StopMeas");                                                                                 \
    if (g_sim) (void)g_sim->tagger->Stop();                                                              \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##GetResolution(int, double* res) {                                                    \
    double base = 0;                                                                                     \
    int steps = 0;                                                                                       \
    P##GetBaseResolution(0, &base, &steps);                                                              \
    *res = base * double(1 << g_stub.binning);                                                           \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##GetCountRate(int, int channel, int* rate) {                                          \
    *rate = (FAM == kPH && channel == 0) ? g_stub.sync_rate / g_stub.sync_div : 1000 * (channel + 1);    \
    return 0;                                                                                            \
  }                                                                                                      \
  extern "C" int P##GetFlags(int, int* flags) {                                                          \
    *flags = g_stub.fifo_full ? (FAM == kPH ? 0x0003 : 0x0002) : 0;                                      \
    return 0;                                                                                            \
  }

PQ_FAMILY_FUNCTIONS(MH_, kMH)
PQ_FAMILY_FUNCTIONS(HH_, kHH)
PQ_FAMILY_FUNCTIONS(PH_, kPH)

// MultiHarp / HydraHarp only.
#define PQ_MULTICHANNEL_FUNCTIONS(P)                                                                 \
  extern "C" int P##Initialize(int, int mode, int refsource) {                                       \
    Log(#P, "Initialize(" + std::to_string(mode) + ")");                                             \
    g_stub.mode = mode;                                                                              \
    return 0;                                                                                        \
  }                                                                                                  \
  extern "C" int P##GetNumOfInputChannels(int, int* n) {                                             \
    *n = 4;                                                                                          \
    return 0;                                                                                        \
  }                                                                                                  \
  extern "C" int P##SetSyncChannelOffset(int, int value) {                                           \
    Log(#P, "SetSyncChannelOffset(" + std::to_string(value) + ")");                                  \
    return 0;                                                                                        \
  }                                                                                                  \
  extern "C" int P##SetInputChannelOffset(int, int channel, int value) {                             \
    Log(#P, "SetInputChannelOffset(" + std::to_string(channel) + "," + std::to_string(value) + ")"); \
    return 0;                                                                                        \
  }                                                                                                  \
  extern "C" int P##SetInputChannelEnable(int, int, int) { return 0; }                               \
  extern "C" int P##GetSyncRate(int, int* rate) {                                                    \
    *rate = g_stub.sync_rate / g_stub.sync_div;                                                      \
    return 0;                                                                                        \
  }

PQ_MULTICHANNEL_FUNCTIONS(MH_)
PQ_MULTICHANNEL_FUNCTIONS(HH_)

extern "C" int HH_Calibrate(int) {
  Log("HH_", "Calibrate");
  return 0;
}
extern "C" int PH_Calibrate(int) {
  Log("PH_", "Calibrate");
  return 0;
}
extern "C" int PH_Initialize(int, int mode) {
  Log("PH_", "Initialize(" + std::to_string(mode) + ")");
  g_stub.mode = mode;
  return 0;
}
extern "C" int PH_SetSyncOffset(int, int value) {
  Log("PH_", "SetSyncOffset(" + std::to_string(value) + ")");
  return 0;
}

// MHLib v3+: ReadFiFo(devidx, buffer, nactual); HHLib / PHLib v3: ReadFiFo(devidx, buffer, count, nactual).
extern "C" int MH_ReadFiFo(int, unsigned* buffer, int* nactual) {
  return ReadFiFo(kMH, "MH_", buffer, 1048576, nactual);
}
extern "C" int HH_ReadFiFo(int, unsigned* buffer, int count, int* nactual) {
  return ReadFiFo(kHH, "HH_", buffer, count, nactual);
}
extern "C" int PH_ReadFiFo(int, unsigned* buffer, int count, int* nactual) {
  return ReadFiFo(kPH, "PH_", buffer, count, nactual);
}

// Test hooks.
extern "C" const char* PQStub_CallLog() { return g_stub.log.c_str(); }
extern "C" void PQStub_Reset(int total_records) {
  g_stub = Stub();
  g_sim.reset();
  g_stub.total = total_records;
}
extern "C" void PQStub_SetFifoFull(int on) { g_stub.fifo_full = on; }
extern "C" void PQStub_SetSyncRate(int hz) { g_stub.sync_rate = hz; }
