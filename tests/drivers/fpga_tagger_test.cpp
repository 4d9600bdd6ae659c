// The FPGA tagger driver through the UsbTransport seam with a fake UTT/1 device, and the protocol on bytes.
#include "drivers/usb/fpga_tagger.h"

#include <gtest/gtest.h>

#include <deque>

#include "core/tttr/event_codec.h"
#include "drivers/usb/fpga_tagger_protocol.h"
#include "tests/support/test_support.h"

namespace umbra::drivers {
namespace {

using umbra::testing::Bytes;

TEST(UttProtocol, CommandAndReplyBytes) {
  const utt::Command c{utt::Opcode::kSetChannelOffset, 7, 2, uint32_t(-150)};
  EXPECT_EQ(utt::EncodeCommand(c), Bytes({0x55, 0x54, 0x54, 0x31, 0x14, 0x00, 0x07, 0x00, 0x02, 0x00, 0x00,
                                          0x00, 0x6a, 0xff, 0xff, 0xff}));
  auto back = utt::DecodeCommand(utt::EncodeCommand(c));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(int32_t(back->arg1), -150);
  const std::string reply = Bytes({0x55, 0x54, 0x54, 0x31, 0x14, 0x80, 0x07, 0x00, 0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(utt::DecodeReply(reply, c).ok());
  const utt::Command other{utt::Opcode::kSetChannelOffset, 8};
  EXPECT_EQ(utt::DecodeReply(reply, other).status().code(), StatusCode::kFormatError);  // wrong sequence
  EXPECT_EQ(utt::DecodeReply(reply.substr(0, 12), c).status().code(), StatusCode::kFormatError);
  std::string bad_magic = reply;
  bad_magic[0] = 'X';
  EXPECT_NE(utt::DecodeReply(bad_magic, c).status().message().find("bad magic"), std::string::npos);
  EXPECT_EQ(utt::DecodeCommand(Bytes({0x55, 0x54, 0x54, 0x31, 0x99, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}))
                .status()
                .code(),
            StatusCode::kNotFound);
}

TEST(UttProtocol, RecordAssemblerJoinsWordsSplitAcrossTransfers) {
  utt::RecordAssembler a;
  std::vector<uint32_t> out;
  a.Feed(Bytes({0x05, 0x90, 0x01}), &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(a.pending_bytes(), 3u);
  a.Feed(Bytes({0x00, 0x01, 0x00, 0x00, 0xfe, 0x07}), &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], 0x00019005u);
  EXPECT_EQ(out[1], 0xfe000001u);
  a.Feed(Bytes({0x00, 0x00, 0x82}), &out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2], 0x82000007u);
}

// A UTT/1 device: answers commands, serves the record bytes in transfers of `chunk` bytes.
class FakeUttDevice : public UsbTransport {
 public:
  struct State {
    std::string records;
    size_t chunk = 7;
    uint32_t flags = 0;
    bool unplugged = false;
    bool garbage_replies = false;
    std::vector<utt::Command> log;
    uint32_t mode = 3, binning = 0, sync_div = 1, marker_mask = 0;
    bool running = false;
  };
  explicit FakeUttDevice(std::shared_ptr<State> s) : s_(std::move(s)) {}
  std::string Describe() const override { return "usb:0x1209:0x0001 (fake)"; }

  Status BulkWrite(uint8_t endpoint, std::string_view bytes, int) override {
    if (s_->unplugged) return NotFoundError(Describe() + ": device disconnected during bulk write");
    EXPECT_EQ(endpoint, utt::kCommandEndpoint);
    auto c = utt::DecodeCommand(bytes);
    utt::Reply r;
    if (!c.ok()) {
      r.status = uint32_t(utt::ReplyStatus::kUnknownOpcode);
      replies_.push_back(utt::EncodeReply(r));
      return Status::Ok();
    }
    s_->log.push_back(*c);
    r.opcode = c->opcode, r.sequence = c->sequence;
    switch (c->opcode) {
      case utt::Opcode::kGetVersion:
        r.value = 1;
        break;
      case utt::Opcode::kGetNumChannels:
        r.value = 2;
        break;
      case utt::Opcode::kGetBaseResolutionFs:
        r.value = 5000;
        break;  // 5 ps
      case utt::Opcode::kGetSerial:
        r.value = 4242;
        break;
      case utt::Opcode::kSetMode:
        s_->mode = c->arg0;
        break;
      case utt::Opcode::kSetSyncDivider:
        if (c->arg0 > 16) r.status = uint32_t(utt::ReplyStatus::kBadArgument);
        s_->sync_div = c->arg0;
        break;
      case utt::Opcode::kSetBinning:
        s_->binning = c->arg0;
        break;
      case utt::Opcode::kSetMarkerEnable:
        s_->marker_mask = c->arg0;
        break;
      case utt::Opcode::kStart:
        s_->running = true;
        break;
      case utt::Opcode::kStop:
        s_->running = false;
        break;
      case utt::Opcode::kGetSyncRate:
        r.value = 10000000 / s_->sync_div;
        break;
      case utt::Opcode::kGetCountRate:
        r.value = 1000 * (c->arg0 + 1);
        break;
      case utt::Opcode::kGetFlags:
        r.value = s_->flags;
        break;
      default:
        break;
    }
    std::string packet = utt::EncodeReply(r);
    if (s_->garbage_replies) packet[5] ^= 0x40;
    replies_.push_back(packet);
    return Status::Ok();
  }

  Result<std::string> BulkRead(uint8_t endpoint, size_t max_bytes, int) override {
    if (s_->unplugged) return NotFoundError(Describe() + ": device disconnected during bulk read");
    if (endpoint == utt::kReplyEndpoint) {
      if (replies_.empty()) return std::string();
      std::string r = replies_.front();
      replies_.pop_front();
      return r;
    }
    EXPECT_EQ(endpoint, utt::kRecordEndpoint);
    if (!s_->running) return std::string();
    const std::string out = s_->records.substr(served_, std::min(s_->chunk, max_bytes));
    served_ += out.size();
    return out;
  }

 private:
  std::shared_ptr<State> s_;
  std::deque<std::string> replies_;
  size_t served_ = 0;
};

std::string Le(const std::vector<uint32_t>& words) {
  std::string s;
  for (uint32_t w : words)
    for (int i = 0; i < 4; ++i) s.push_back(char((w >> (8 * i)) & 0xFF));
  return s;
}

TEST(FpgaTagger, ConfiguresStreamsRecordsAndReportsRates) {
  auto state = std::make_shared<FakeUttDevice::State>();
  // Generic T3: photon ch field 0, dtime 100, nsync 5; overflow x1; marker 1 at nsync 7; photon ch 1.
  const std::vector<uint32_t> words = {0x00019005u, 0xFE000001u, 0x82000007u, 0x02000C08u};
  state->records = Le(words);
  auto tagger = OpenFpgaTagger(std::make_unique<FakeUttDevice>(state));
  ASSERT_TRUE(tagger.ok()) << tagger.status().ToString();
  auto info = (*tagger)->Info();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->num_channels, 2);
  EXPECT_EQ(info->serial, "4242");
  EXPECT_DOUBLE_EQ(info->base_resolution_s, 5e-12);

  TaggerConfig config;
  config.mode = TaggerMode::kT3;
  config.sync_divider = 2;
  config.binning = 3;
  config.channel_offset_ps = {0, -150};
  ASSERT_TRUE((*tagger)->Configure(config).ok());
  EXPECT_EQ(state->sync_div, 2u);
  EXPECT_EQ(state->marker_mask, 0xFu);
  EXPECT_EQ((*tagger)->record_type(), tttr::kGenericT3);
  EXPECT_DOUBLE_EQ((*tagger)->resolution_s(), 40e-12);
  ASSERT_TRUE((*tagger)->Start().ok());
  EXPECT_DOUBLE_EQ((*tagger)->global_resolution_s(), 1.0 / 5e6);

  std::vector<uint32_t> got;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE((*tagger)->ReadRecords(&got).ok());
  EXPECT_EQ(got, words);  // bit-exact, whatever the transfer boundaries
  // And they decode as the generic T3 layout says.
  tttr::EventDecoder decoder(*tttr::FindRecordFormat((*tagger)->record_type()));
  std::vector<tttr::Event> events;
  decoder.Decode(got, [&](const tttr::Event& e) { events.push_back(e); });
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].kind, tttr::RecordKind::kPhoton);
  EXPECT_EQ(events[0].dtime, 100);
  EXPECT_EQ(events[0].time, 5u);
  EXPECT_EQ(events[2].kind, tttr::RecordKind::kMarker);
  EXPECT_EQ(events[2].time, 1024u + 7u);
  EXPECT_EQ(events[3].dtime, 3);

  auto rates = (*tagger)->GetCountRates();
  ASSERT_TRUE(rates.ok());
  EXPECT_DOUBLE_EQ(rates->sync_hz, 5e6);
  EXPECT_EQ(rates->channel_hz, (std::vector<double>{1000, 2000}));
  ASSERT_TRUE((*tagger)->Stop().ok());
  EXPECT_FALSE(state->running);
}

TEST(FpgaTagger, FaultsNameTheDevice) {
  auto state = std::make_shared<FakeUttDevice::State>();
  auto tagger = OpenFpgaTagger(std::make_unique<FakeUttDevice>(state));
  ASSERT_TRUE(tagger.ok());
  TaggerConfig bad;
  bad.sync_divider = 32;
  Status refused = (*tagger)->Configure(bad);  // a power of two, but more than this device divides by
  EXPECT_EQ(refused.code(), StatusCode::kDeviceError);
  EXPECT_NE(refused.message().find("SET_SYNC_DIVIDER failed: bad argument"), std::string::npos)
      << refused.message();
  ASSERT_TRUE((*tagger)->Start().ok());
  std::vector<uint32_t> got;
  state->flags = utt::kFlagFifoOverflow;
  Status overflow = (*tagger)->ReadRecords(&got);
  EXPECT_EQ(overflow.code(), StatusCode::kDeviceError);
  EXPECT_NE(overflow.message().find("usb:0x1209:0x0001 (fake): FIFO overflow"), std::string::npos)
      << overflow.message();
  state->flags = utt::kFlagSyncLost;
  EXPECT_NE((*tagger)->ReadRecords(&got).message().find("laser sync lost"), std::string::npos);
  state->flags = 0;
  state->garbage_replies = true;
  Status garbage = (*tagger)->ReadRecords(&got);
  EXPECT_EQ(garbage.code(), StatusCode::kDeviceError);
  EXPECT_NE(garbage.message().find("garbage reply"), std::string::npos);
  state->garbage_replies = false;
  state->unplugged = true;
  Status gone = (*tagger)->ReadRecords(&got);
  EXPECT_EQ(gone.code(), StatusCode::kNotFound);
  EXPECT_NE(gone.message().find("disconnected"), std::string::npos);
}

TEST(FpgaTagger, RefusesAnotherProtocolVersion) {
  class OldDevice : public FakeUttDevice {
   public:
    using FakeUttDevice::FakeUttDevice;
    Result<std::string> BulkRead(uint8_t endpoint, size_t max_bytes, int t) override {
      auto r = FakeUttDevice::BulkRead(endpoint, max_bytes, t);
      if (r.ok() && endpoint == utt::kReplyEndpoint && r->size() == 16) (*r)[12] = 2;  // version 2
      return r;
    }
  };
  auto tagger = OpenFpgaTagger(std::make_unique<OldDevice>(std::make_shared<FakeUttDevice::State>()));
  EXPECT_EQ(tagger.status().code(), StatusCode::kDeviceError);
  EXPECT_NE(tagger.status().message().find("protocol version 2"), std::string::npos);
}

TEST(UsbDiscovery, AddressesNamesAndHotUnplug) {
  auto a = ParseUsbAddress("0x0e0d:0x0013:1052684");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->vid, 0x0e0d);
  EXPECT_EQ(a->pid, 0x0013);
  EXPECT_EQ(a->serial, "1052684");
  auto plain = ParseUsbAddress("1209:0001");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->pid, 1);
  EXPECT_FALSE(ParseUsbAddress("0e0d").ok());
  EXPECT_FALSE(ParseUsbAddress("zz:0001").ok());
  EXPECT_EQ(PicoQuantModelName(0x0003), "PicoHarp 300");
  EXPECT_EQ(PicoQuantModelName(0x0013), "MultiHarp 150/160");
  EXPECT_EQ(PicoQuantModelName(0x7777), "");

  std::vector<UsbDeviceInfo> bus = {{0x0e0d, 0x0013, 1, 4, "", ""}, {0x046d, 0xc52b, 1, 2, "", ""}};
  UsbWatcher watcher(kPicoQuantVendorId, 0, [&] { return bus; });
  ASSERT_EQ(watcher.present().size(), 1u);
  EXPECT_TRUE(watcher.Poll().arrived.empty());
  bus.erase(bus.begin());  // unplugged
  UsbChanges gone = watcher.Poll();
  ASSERT_EQ(gone.departed.size(), 1u);
  EXPECT_EQ(gone.departed[0].pid, 0x0013);
  bus.push_back({0x0e0d, 0x0013, 1, 5, "", ""});  // replugged: a new address
  UsbChanges back = watcher.Poll();
  ASSERT_EQ(back.arrived.size(), 1u);
  EXPECT_EQ(back.arrived[0].address, 5);
  // The real enumeration runs (on a machine without USB it is simply empty).
  for (const UsbDeviceInfo& d : ListUsbDevices()) {
    if (d.vid == kPicoQuantVendorId) {
      EXPECT_NE(d.name.find("PicoQuant"), std::string::npos);
    }
  }
}

TEST(UsbDiscovery, OpeningAnAbsentDeviceIsNotFound) {
  auto t = OpenLibusbTransport({0x1209, 0x0001, "no-such-serial"});
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("usb:0x1209:0x0001:no-such-serial"), std::string::npos)
      << t.status().message();
}

}  // namespace
}  // namespace umbra::drivers
