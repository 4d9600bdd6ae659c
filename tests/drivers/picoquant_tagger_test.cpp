// The dlopen PicoQuant driver against the stub vendor library built by these tests (picoquant_stub.cpp).
#include "drivers/picoquant/picoquant_tagger.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include "core/tttr/event_codec.h"
#include "drivers/registry.h"

namespace umbra::drivers {
namespace {

class PicoQuantStub : public ::testing::Test {
 protected:
  void SetUp() override {
    handle_ = dlopen(UMBRA_PICOQUANT_STUB, RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(handle_, nullptr) << dlerror();
    log_ = reinterpret_cast<const char* (*)()>(dlsym(handle_, "PQStub_CallLog"));
    reset_ = reinterpret_cast<void (*)(int)>(dlsym(handle_, "PQStub_Reset"));
    fifo_full_ = reinterpret_cast<void (*)(int)>(dlsym(handle_, "PQStub_SetFifoFull"));
    sync_ = reinterpret_cast<void (*)(int)>(dlsym(handle_, "PQStub_SetSyncRate"));
    reset_(1024);
  }
  void TearDown() override { dlclose(handle_); }
  std::string Log() const { return log_(); }

  void* handle_ = nullptr;
  const char* (*log_)() = nullptr;
  void (*reset_)(int) = nullptr;
  void (*fifo_full_)(int) = nullptr;
  void (*sync_)(int) = nullptr;
};

TEST_F(PicoQuantStub, MultiHarpFollowsTheDemoCallSequenceAndStreamsRecords) {
  DeviceContext ctx;
  auto tagger = OpenTagger(std::string("picoquant:mhlib?device=0&lib=") + UMBRA_PICOQUANT_STUB, ctx);
  ASSERT_TRUE(tagger.ok()) << tagger.status().ToString();
  auto info = (*tagger)->Info();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->serial, "STUB0001");
  EXPECT_EQ(info->num_channels, 4);
  EXPECT_NE(info->model.find("MultiHarp 150 4N"), std::string::npos);

  TaggerConfig config;
  config.sync_divider = 2;
  config.binning = 1;
  config.sync_offset_ps = 25;
  config.channel_offset_ps = {0, 0, -300};
  ASSERT_TRUE((*tagger)->Configure(config).ok());
  EXPECT_EQ((*tagger)->record_type(), tttr::kGenericT3);
  EXPECT_DOUBLE_EQ((*tagger)->resolution_s(), 160e-12);
  ASSERT_TRUE((*tagger)->Start().ok());
  EXPECT_DOUBLE_EQ((*tagger)->global_resolution_s(), 1.0 / 5e6);

  std::vector<uint32_t> records;
  for (int i = 0; i < 8; ++i) ASSERT_TRUE((*tagger)->ReadRecords(&records).ok());
  ASSERT_EQ(records.size(), 1024u);
  tttr::EventDecoder decoder(*tttr::FindRecordFormat((*tagger)->record_type()));
  size_t photons = 0, overflows = 0;
  EXPECT_EQ(decoder.Decode(records,
                           [&](const tttr::Event& e) {
                             photons += e.kind == tttr::RecordKind::kPhoton;
                             overflows += e.kind == tttr::RecordKind::kOverflow;
                           }),
            records.size());
  EXPECT_EQ(overflows, 64u);
  EXPECT_EQ(photons, 960u);
  ASSERT_TRUE((*tagger)->Stop().ok());
  tagger->reset();
  EXPECT_EQ(Log(),
            "MH_OpenDevice(0);MH_Initialize(3);MH_SetSyncDiv(2);MH_SetSyncChannelOffset(25);"
            "MH_SetInputChannelOffset(0,0);MH_SetInputChannelOffset(1,0);MH_SetInputChannelOffset(2,-300);"
            "MH_SetInputChannelOffset(3,0);MH_SetBinning(1);MH_StartMeas;"
            "MH_ReadFiFo;MH_ReadFiFo;MH_ReadFiFo;MH_ReadFiFo;MH_ReadFiFo;MH_ReadFiFo;MH_ReadFiFo;MH_ReadFiFo;"
            "MH_StopMeas;MH_CloseDevice;");
}

TEST_F(PicoQuantStub, HydraHarpAndPicoHarpUseTheirSignaturesAndLayouts) {
  struct Case {
    PicoQuantFamily family;
    uint32_t t3;
    const char* expect_log_start;
  } cases[] = {
      {PicoQuantFamily::kHydraHarp, tttr::kHydraHarpV2T3, "HH_OpenDevice(0);HH_Initialize(3);HH_Calibrate;"},
      {PicoQuantFamily::kPicoHarp, tttr::kPicoHarpT3, "PH_OpenDevice(0);PH_Initialize(3);PH_Calibrate;"}};
  for (const Case& c : cases) {
    reset_(300);
    PicoQuantOptions o;
    o.family = c.family;
    o.library_path = UMBRA_PICOQUANT_STUB;
    auto tagger = OpenPicoQuantTagger(o);
    ASSERT_TRUE(tagger.ok()) << tagger.status().ToString();
    ASSERT_TRUE((*tagger)->Configure(TaggerConfig()).ok());
    EXPECT_EQ((*tagger)->record_type(), c.t3);
    ASSERT_TRUE((*tagger)->Start().ok());
    std::vector<uint32_t> records;
    for (int i = 0; i < 3; ++i) ASSERT_TRUE((*tagger)->ReadRecords(&records).ok());
    EXPECT_EQ(records.size(), 300u);
    tttr::EventDecoder decoder(*tttr::FindRecordFormat(c.t3));
    EXPECT_EQ(decoder.Decode(records, [](const tttr::Event&) {}), records.size());  // every record valid
    auto rates = (*tagger)->GetCountRates();
    ASSERT_TRUE(rates.ok());
    EXPECT_DOUBLE_EQ(rates->sync_hz, 1e7);
    EXPECT_EQ(Log().rfind(c.expect_log_start, 0), 0u) << Log();
  }
}

TEST_F(PicoQuantStub, ModeChangeReinitialisesAndT2UsesTheT2Layout) {
  PicoQuantOptions o;
  o.library_path = UMBRA_PICOQUANT_STUB;
  auto tagger = OpenPicoQuantTagger(o);
  ASSERT_TRUE(tagger.ok());
  TaggerConfig t2;
  t2.mode = TaggerMode::kT2;
  ASSERT_TRUE((*tagger)->Configure(t2).ok());
  EXPECT_EQ((*tagger)->record_type(), tttr::kGenericT2);
  EXPECT_DOUBLE_EQ((*tagger)->resolution_s(), 80e-12);
  EXPECT_NE(Log().find("MH_CloseDevice;MH_OpenDevice(0);MH_Initialize(2);"), std::string::npos) << Log();
}

TEST_F(PicoQuantStub, FaultsAreClear) {
  PicoQuantOptions o;
  o.library_path = UMBRA_PICOQUANT_STUB;
  o.device_index = 3;  // the stub has one device
  auto absent = OpenPicoQuantTagger(o);
  EXPECT_EQ(absent.status().code(), StatusCode::kNotFound);
  EXPECT_NE(absent.status().message().find("MH_OpenDevice failed: stub error -1"), std::string::npos)
      << absent.status().message();

  o.device_index = 0;
  o.sync_wait_ms = 200;
  auto tagger = OpenPicoQuantTagger(o);
  ASSERT_TRUE(tagger.ok());
  ASSERT_TRUE((*tagger)->Configure(TaggerConfig()).ok());
  sync_(0);
  Status no_sync = (*tagger)->Start();
  EXPECT_EQ(no_sync.code(), StatusCode::kDeviceError);
  EXPECT_NE(no_sync.message().find("no sync signal within 200 ms"), std::string::npos) << no_sync.message();
  sync_(10000000);
  ASSERT_TRUE((*tagger)->Start().ok());
  fifo_full_(1);
  std::vector<uint32_t> records;
  Status overflow = (*tagger)->ReadRecords(&records);
  EXPECT_EQ(overflow.code(), StatusCode::kDeviceError);
  EXPECT_NE(overflow.message().find("picoquant:mhlib?device=0"), std::string::npos);
  EXPECT_NE(overflow.message().find("FIFO overflow"), std::string::npos);
}

TEST(PicoQuantLibrary, MissingLibraryOrFunctionIsNotFound) {
  PicoQuantOptions o;
  o.library_path = "/nonexistent/libmhlib.so";
  auto missing = OpenPicoQuantTagger(o);
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("vendor library not found"), std::string::npos);
  o.library_path = "libserialport.so.0";  // a real library without the vendor functions
  auto wrong = OpenPicoQuantTagger(o);
  EXPECT_EQ(wrong.status().code(), StatusCode::kNotFound);
  EXPECT_NE(wrong.status().message().find("lacks the function MH_GetErrorString"), std::string::npos)
      << wrong.status().message();
  EXPECT_FALSE(PicoQuantFamilyFromName("thlib").ok());
}

}  // namespace
}  // namespace umbra::drivers
