#include "drivers/usb/fpga_tagger.h"

#include <fmt/format.h>

#include "drivers/usb/fpga_tagger_protocol.h"

namespace umbra::drivers {

namespace {

class FpgaTagger : public TimeTagger {
 public:
  FpgaTagger(std::unique_ptr<UsbTransport> t, const FpgaTaggerOptions& o) : t_(std::move(t)), o_(o) {}

  Status Init() {
    UMBRA_ASSIGN_OR_RETURN(uint32_t version, Call(utt::Opcode::kGetVersion));
    if (version != utt::kProtocolVersion)
      return DeviceError(fmt::format("{}: speaks UTT protocol version {}, this driver version {}", Describe(),
                                     version, utt::kProtocolVersion));
    UMBRA_ASSIGN_OR_RETURN(uint32_t channels, Call(utt::Opcode::kGetNumChannels));
    UMBRA_ASSIGN_OR_RETURN(uint32_t fs, Call(utt::Opcode::kGetBaseResolutionFs));
    UMBRA_ASSIGN_OR_RETURN(uint32_t serial, Call(utt::Opcode::kGetSerial));
    if (channels == 0 || channels > 64 || fs == 0)
      return DeviceError(
          fmt::format("{}: implausible description ({} channels, {} fs)", Describe(), channels, fs));
    info_.model = "UTT/1 FPGA time tagger";
    info_.serial = std::to_string(serial);
    info_.num_channels = int(channels);
    info_.base_resolution_s = fs * 1e-15;
    return Status::Ok();
  }

  std::string Describe() const override { return t_->Describe(); }
  Result<TaggerInfo> Info() override { return info_; }

  Status Configure(const TaggerConfig& c) override {
    UMBRA_RETURN_IF_ERROR(c.Validate().WithContext(Describe()));
    if (running_) return InvalidArgumentError(Describe() + ": cannot configure while a measurement runs");
    UMBRA_RETURN_IF_ERROR(Call(utt::Opcode::kSetMode, c.mode == TaggerMode::kT2 ? 2 : 3).status());
    UMBRA_RETURN_IF_ERROR(Call(utt::Opcode::kSetSyncDivider, uint32_t(c.sync_divider)).status());
    UMBRA_RETURN_IF_ERROR(Call(utt::Opcode::kSetBinning, uint32_t(c.binning)).status());
    UMBRA_RETURN_IF_ERROR(Call(utt::Opcode::kSetSyncOffset, uint32_t(c.sync_offset_ps)).status());
    for (int ch = 0; ch < info_.num_channels; ++ch) {
      UMBRA_RETURN_IF_ERROR(
          Call(utt::Opcode::kSetChannelOffset, uint32_t(ch), uint32_t(c.offset_ps(ch))).status());
      UMBRA_RETURN_IF_ERROR(
          Call(utt::Opcode::kSetChannelEnable, uint32_t(ch), c.enabled(ch) ? 1 : 0).status());
    }
    UMBRA_RETURN_IF_ERROR(Call(utt::Opcode::kSetMarkerEnable, c.markers_enabled ? 0xF : 0).status());
    config_ = c;
    return Status::Ok();
  }

  uint32_t record_type() const override {
    return config_.mode == TaggerMode::kT2 ? tttr::kGenericT2 : tttr::kGenericT3;
  }
  double resolution_s() const override {
    return config_.mode == TaggerMode::kT2 ? info_.base_resolution_s
                                           : info_.base_resolution_s * (1 << config_.binning);
  }
  double global_resolution_s() const override {
    if (config_.mode == TaggerMode::kT2) return info_.base_resolution_s;
    return sync_rate_hz_ > 0 ? 1.0 / sync_rate_hz_ : 0.0;
  }

  Status Start() override {
    UMBRA_ASSIGN_OR_RETURN(uint32_t sync, Call(utt::Opcode::kGetSyncRate));
    sync_rate_hz_ = sync;
    UMBRA_RETURN_IF_ERROR(Call(utt::Opcode::kStart).status());
    running_ = true;
    return Status::Ok();
  }

  Status Stop() override {
    running_ = false;
    return Call(utt::Opcode::kStop).status();
  }

  Status ReadRecords(std::vector<uint32_t>* records) override {
    UMBRA_ASSIGN_OR_RETURN(std::string bytes,
                           t_->BulkRead(utt::kRecordEndpoint, o_.read_bytes, o_.read_timeout_ms));
    assembler_.Feed(bytes, records);
    UMBRA_ASSIGN_OR_RETURN(uint32_t flags, Call(utt::Opcode::kGetFlags));
    if (flags & utt::kFlagFifoOverflow)
      return DeviceError(
          fmt::format("{}: FIFO overflow: the device dropped records (lower the count rate)", Describe()));
    if (flags & utt::kFlagSyncLost)
      return DeviceError(fmt::format("{}: laser sync lost (no signal on the sync input)", Describe()));
    return Status::Ok();
  }

  Result<CountRates> GetCountRates() override {
    CountRates r;
    UMBRA_ASSIGN_OR_RETURN(uint32_t sync, Call(utt::Opcode::kGetSyncRate));
    r.sync_hz = sync;
    for (int ch = 0; ch < info_.num_channels; ++ch) {
      UMBRA_ASSIGN_OR_RETURN(uint32_t rate, Call(utt::Opcode::kGetCountRate, uint32_t(ch)));
      r.channel_hz.push_back(rate);
    }
    return r;
  }

 private:
  Result<uint32_t> Call(utt::Opcode op, uint32_t arg0 = 0, uint32_t arg1 = 0) {
    const utt::Command c{op, ++sequence_, arg0, arg1};
    UMBRA_RETURN_IF_ERROR(t_->BulkWrite(utt::kCommandEndpoint, utt::EncodeCommand(c), o_.command_timeout_ms));
    UMBRA_ASSIGN_OR_RETURN(std::string bytes,
                           t_->BulkRead(utt::kReplyEndpoint, utt::kPacketSize, o_.command_timeout_ms));
    if (bytes.empty())
      return TimeoutError(fmt::format("{}: no reply to {} within {} ms", Describe(), utt::OpcodeName(op),
                                      o_.command_timeout_ms));
    Result<utt::Reply> reply = utt::DecodeReply(bytes, c);
    if (!reply.ok())
      return DeviceError(fmt::format("{}: garbage reply: {}", Describe(), reply.status().message()));
    if (reply->status != 0)
      return DeviceError(fmt::format("{}: {} failed: {}", Describe(), utt::OpcodeName(op),
                                     utt::ReplyStatusName(reply->status)));
    return reply->value;
  }

  std::unique_ptr<UsbTransport> t_;
  FpgaTaggerOptions o_;
  TaggerInfo info_;
  TaggerConfig config_;
  uint16_t sequence_ = 0;
  double sync_rate_hz_ = 0.0;
  bool running_ = false;
  utt::RecordAssembler assembler_;
};

}  // namespace

Result<std::unique_ptr<TimeTagger>> OpenFpgaTagger(std::unique_ptr<UsbTransport> transport,
                                                   const FpgaTaggerOptions& o) {
  auto tagger = std::make_unique<FpgaTagger>(std::move(transport), o);
  UMBRA_RETURN_IF_ERROR(tagger->Init());
  return std::unique_ptr<TimeTagger>(std::move(tagger));
}

Backend FpgaTaggerBackend() {
  return {
      .kind = DeviceKind::kTagger,
      .scheme = "usb",
      .summary = "USB FPGA time tagger speaking UTT/1, generic T2/T3 records on bulk endpoint 0x82",
      .example = "usb:0x1209:0x0001",
      .capabilities = {IntSetting("interface", "", 0, 15, "0", "USB interface to claim"),
                       IntSetting("timeout_ms", "ms", 1, 60000, "500", "command reply timeout"),
                       IntSetting("read_timeout_ms", "ms", 1, 10000, "20",
                                  "one bulk read of the record endpoint")},
      .open_tagger = [](const ConnectionString& c, const Settings& s,
                        DeviceContext&) -> Result<std::unique_ptr<TimeTagger>> {
        UMBRA_ASSIGN_OR_RETURN(UsbAddress address, ParseUsbAddress(c.target));
        UMBRA_ASSIGN_OR_RETURN(std::unique_ptr<UsbTransport> t,
                               OpenLibusbTransport(address, s.integer("interface")));
        FpgaTaggerOptions o;
        o.command_timeout_ms = s.integer("timeout_ms");
        o.read_timeout_ms = s.integer("read_timeout_ms");
        return OpenFpgaTagger(std::move(t), o);
      },
  };
}

}  // namespace umbra::drivers
