#include "drivers/picoquant/picoquant_tagger.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <chrono>
#include <thread>

namespace umbra::drivers {

namespace {

constexpr int kModeT2 = 2;
constexpr int kModeT3 = 3;

// One function table for the three libraries; the prefix (MH_, HH_, PH_) and a few signatures differ.
struct Api {
  int (*GetErrorString)(char*, int) = nullptr;
  int (*OpenDevice)(int, char*) = nullptr;
  int (*CloseDevice)(int) = nullptr;
  int (*Initialize3)(int, int, int) = nullptr;  // MH, HH: (dev, mode, refsource)
  int (*Initialize2)(int, int) = nullptr;       // PH: (dev, mode)
  int (*Calibrate)(int) = nullptr;              // HH, PH
  int (*GetHardwareInfo)(int, char*, char*, char*) = nullptr;
  int (*GetNumOfInputChannels)(int, int*) = nullptr;  // MH, HH
  int (*GetBaseResolution)(int, double*, int*) = nullptr;
  int (*SetSyncDiv)(int, int) = nullptr;
  int (*SetSyncOffset)(int, int) = nullptr;               // MH/HH SetSyncChannelOffset, PH SetSyncOffset
  int (*SetInputChannelOffset)(int, int, int) = nullptr;  // MH, HH
  int (*SetInputChannelEnable)(int, int, int) = nullptr;  // MH, HH
  int (*SetBinning)(int, int) = nullptr;
  int (*SetMarkerEnable)(int, int, int, int, int) = nullptr;
  int (*StartMeas)(int, int) = nullptr;
  int (*StopMeas)(int) = nullptr;
  int (*ReadFiFo3)(int, unsigned*, int*) = nullptr;       // MH
  int (*ReadFiFo4)(int, unsigned*, int, int*) = nullptr;  // HH, PH
  int (*GetResolution)(int, double*) = nullptr;
  int (*GetSyncRate)(int, int*) = nullptr;  // MH, HH (PH: count rate of channel 0)
  int (*GetCountRate)(int, int, int*) = nullptr;
  int (*GetFlags)(int, int*) = nullptr;
};

struct FamilyTraits {
  const char* prefix;
  const char* model;
  int fifo_words;      // TTREADMAX of the demos
  int flag_fifo_full;  // FLAG_FIFOFULL
  uint32_t t2, t3;     // record types
};

FamilyTraits Traits(PicoQuantFamily f) {
  switch (f) {
    case PicoQuantFamily::kMultiHarp:
      return {"MH_", "MultiHarp", 1048576, 0x0002, tttr::kGenericT2, tttr::kGenericT3};
    case PicoQuantFamily::kHydraHarp:
      return {"HH_", "HydraHarp", 131072, 0x0002, tttr::kHydraHarpV2T2, tttr::kHydraHarpV2T3};
    case PicoQuantFamily::kPicoHarp:
      return {"PH_", "PicoHarp", 131072, 0x0003, tttr::kPicoHarpT2, tttr::kPicoHarpT3};
  }
  return {"", "", 0, 0, 0, 0};
}

class PicoQuantTagger : public TimeTagger {
 public:
  PicoQuantTagger(void* lib, std::string path, const PicoQuantOptions& o)
      : lib_(lib), path_(std::move(path)), o_(o), traits_(Traits(o.family)) {
    name_ = fmt::format("picoquant:{}?device={} ({})", PicoQuantLibraryName(o.family), o.device_index, path_);
    fifo_.resize(size_t(traits_.fifo_words));
  }
  ~PicoQuantTagger() override {
    if (open_) {
      if (running_) api_.StopMeas(o_.device_index);
      api_.CloseDevice(o_.device_index);
    }
    dlclose(lib_);
  }

  Status Bind() {
    const bool pico = o_.family == PicoQuantFamily::kPicoHarp;
    const bool multi = o_.family == PicoQuantFamily::kMultiHarp;
    UMBRA_RETURN_IF_ERROR(Sym("GetErrorString", &api_.GetErrorString));
    UMBRA_RETURN_IF_ERROR(Sym("OpenDevice", &api_.OpenDevice));
    UMBRA_RETURN_IF_ERROR(Sym("CloseDevice", &api_.CloseDevice));
    UMBRA_RETURN_IF_ERROR(pico ? Sym("Initialize", &api_.Initialize2) : Sym("Initialize", &api_.Initialize3));
    if (!multi) UMBRA_RETURN_IF_ERROR(Sym("Calibrate", &api_.Calibrate));
    UMBRA_RETURN_IF_ERROR(Sym("GetHardwareInfo", &api_.GetHardwareInfo));
    if (!pico) UMBRA_RETURN_IF_ERROR(Sym("GetNumOfInputChannels", &api_.GetNumOfInputChannels));
    UMBRA_RETURN_IF_ERROR(Sym("GetBaseResolution", &api_.GetBaseResolution));
    UMBRA_RETURN_IF_ERROR(Sym("SetSyncDiv", &api_.SetSyncDiv));
    UMBRA_RETURN_IF_ERROR(Sym(pico ? "SetSyncOffset" : "SetSyncChannelOffset", &api_.SetSyncOffset));
    if (!pico) {
      UMBRA_RETURN_IF_ERROR(Sym("SetInputChannelOffset", &api_.SetInputChannelOffset));
      UMBRA_RETURN_IF_ERROR(Sym("SetInputChannelEnable", &api_.SetInputChannelEnable));
      UMBRA_RETURN_IF_ERROR(Sym("GetSyncRate", &api_.GetSyncRate));
    }
    UMBRA_RETURN_IF_ERROR(Sym("SetBinning", &api_.SetBinning));
    UMBRA_RETURN_IF_ERROR(Sym("SetMarkerEnable", &api_.SetMarkerEnable));
    UMBRA_RETURN_IF_ERROR(Sym("StartMeas", &api_.StartMeas));
    UMBRA_RETURN_IF_ERROR(Sym("StopMeas", &api_.StopMeas));
    UMBRA_RETURN_IF_ERROR(multi ? Sym("ReadFiFo", &api_.ReadFiFo3) : Sym("ReadFiFo", &api_.ReadFiFo4));
    UMBRA_RETURN_IF_ERROR(Sym("GetResolution", &api_.GetResolution));
    UMBRA_RETURN_IF_ERROR(Sym("GetCountRate", &api_.GetCountRate));
    UMBRA_RETURN_IF_ERROR(Sym("GetFlags", &api_.GetFlags));
    return Status::Ok();
  }

  Status OpenAndInitialize(TaggerMode mode) {
    char serial[16] = {0};
    const int rc = api_.OpenDevice(o_.device_index, serial);
    if (rc < 0) return Fail(rc, "OpenDevice", /*missing=*/true);
    open_ = true;
    info_.serial = serial;
    const int m = mode == TaggerMode::kT2 ? kModeT2 : kModeT3;
    UMBRA_RETURN_IF_ERROR(Check(
        api_.Initialize3 ? api_.Initialize3(o_.device_index, m, 0) : api_.Initialize2(o_.device_index, m),
        "Initialize"));
    if (api_.Calibrate) UMBRA_RETURN_IF_ERROR(Check(api_.Calibrate(o_.device_index), "Calibrate"));
    char model[32] = {0}, part[16] = {0}, version[16] = {0};
    UMBRA_RETURN_IF_ERROR(
        Check(api_.GetHardwareInfo(o_.device_index, model, part, version), "GetHardwareInfo"));
    info_.model = fmt::format("PicoQuant {} (part {}, version {})", model, part, version);
    int channels = 1;  // the PicoHarp 300 has one detector input besides the sync
    if (api_.GetNumOfInputChannels)
      UMBRA_RETURN_IF_ERROR(
          Check(api_.GetNumOfInputChannels(o_.device_index, &channels), "GetNumOfInputChannels"));
    info_.num_channels = channels;
    double base = 0;
    int steps = 0;
    UMBRA_RETURN_IF_ERROR(Check(api_.GetBaseResolution(o_.device_index, &base, &steps), "GetBaseResolution"));
    info_.base_resolution_s = base * 1e-12;
    config_.mode = mode;
    return Status::Ok();
  }

  std::string Describe() const override { return name_; }
  Result<TaggerInfo> Info() override { return info_; }

  Status Configure(const TaggerConfig& c) override {
    UMBRA_RETURN_IF_ERROR(c.Validate().WithContext(name_));
    if (running_) return InvalidArgumentError(name_ + ": cannot configure while a measurement runs");
    if (c.mode != config_.mode) {  // the measurement mode is fixed by Initialize: reopen
      UMBRA_RETURN_IF_ERROR(Check(api_.CloseDevice(o_.device_index), "CloseDevice"));
      open_ = false;
      UMBRA_RETURN_IF_ERROR(OpenAndInitialize(c.mode));
    }
    const int dev = o_.device_index;
    UMBRA_RETURN_IF_ERROR(Check(api_.SetSyncDiv(dev, c.sync_divider), "SetSyncDiv"));
    UMBRA_RETURN_IF_ERROR(Check(api_.SetSyncOffset(dev, c.sync_offset_ps), "SetSyncChannelOffset"));
    for (int ch = 0; ch < info_.num_channels && api_.SetInputChannelOffset; ++ch) {
      UMBRA_RETURN_IF_ERROR(
          Check(api_.SetInputChannelOffset(dev, ch, c.offset_ps(ch)), "SetInputChannelOffset"));
      UMBRA_RETURN_IF_ERROR(
          Check(api_.SetInputChannelEnable(dev, ch, c.enabled(ch) ? 1 : 0), "SetInputChannelEnable"));
    }
    if (c.mode == TaggerMode::kT3)
      UMBRA_RETURN_IF_ERROR(Check(api_.SetBinning(dev, c.binning), "SetBinning"));
    const int m = c.markers_enabled ? 1 : 0;
    UMBRA_RETURN_IF_ERROR(Check(api_.SetMarkerEnable(dev, m, m, m, m), "SetMarkerEnable"));
    UMBRA_RETURN_IF_ERROR(Check(api_.GetResolution(dev, &resolution_ps_), "GetResolution"));
    config_ = c;
    // The sync period as the meter reads it now, so that global_resolution_s() is known before Start
    // (a histogrammer is set up before the measurement starts); Start measures it again.
    UMBRA_ASSIGN_OR_RETURN(const CountRates rates, GetCountRates());
    sync_rate_hz_ = rates.sync_hz;
    return Status::Ok();
  }

  uint32_t record_type() const override { return config_.mode == TaggerMode::kT2 ? traits_.t2 : traits_.t3; }
  double resolution_s() const override {
    if (config_.mode == TaggerMode::kT2 || resolution_ps_ <= 0) return info_.base_resolution_s;
    return resolution_ps_ * 1e-12;
  }
  double global_resolution_s() const override {
    if (config_.mode == TaggerMode::kT2) return info_.base_resolution_s;
    return sync_rate_hz_ > 0 ? 1.0 / sync_rate_hz_ : 0.0;
  }

  Status Start() override {
    UMBRA_ASSIGN_OR_RETURN(CountRates rates, GetCountRates());
    for (int waited_ms = 0; rates.sync_hz <= 0 && waited_ms < o_.sync_wait_ms; waited_ms += 100) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      UMBRA_ASSIGN_OR_RETURN(rates, GetCountRates());
    }
    if (rates.sync_hz <= 0)
      return DeviceError(fmt::format("{}: no sync signal within {} ms (laser sync lost or not connected)",
                                     name_, o_.sync_wait_ms));
    sync_rate_hz_ = rates.sync_hz;
    UMBRA_RETURN_IF_ERROR(Check(api_.StartMeas(o_.device_index, o_.acquisition_ms), "StartMeas"));
    running_ = true;
    return Status::Ok();
  }

  Status Stop() override {
    if (!running_) return Status::Ok();
    running_ = false;
    return Check(api_.StopMeas(o_.device_index), "StopMeas");
  }

  Status ReadRecords(std::vector<uint32_t>* records) override {
    int flags = 0;
    UMBRA_RETURN_IF_ERROR(Check(api_.GetFlags(o_.device_index, &flags), "GetFlags"));
    if ((flags & traits_.flag_fifo_full) == traits_.flag_fifo_full)
      return DeviceError(name_ + ": FIFO overflow: the device dropped records (lower the count rate)");
    int n = 0;
    const int rc = api_.ReadFiFo3 ? api_.ReadFiFo3(o_.device_index, fifo_.data(), &n)
                                  : api_.ReadFiFo4(o_.device_index, fifo_.data(), traits_.fifo_words, &n);
    UMBRA_RETURN_IF_ERROR(Check(rc, "ReadFiFo"));
    if (n < 0 || n > traits_.fifo_words)
      return DeviceError(fmt::format("{}: ReadFiFo returned {} records", name_, n));
    records->insert(records->end(), fifo_.begin(), fifo_.begin() + n);
    return Status::Ok();
  }

  Result<CountRates> GetCountRates() override {
    CountRates r;
    int sync = 0;
    if (api_.GetSyncRate)
      UMBRA_RETURN_IF_ERROR(Check(api_.GetSyncRate(o_.device_index, &sync), "GetSyncRate"));
    else
      UMBRA_RETURN_IF_ERROR(Check(api_.GetCountRate(o_.device_index, 0, &sync), "GetCountRate"));
    r.sync_hz = sync;
    const int first = api_.GetSyncRate ? 0 : 1;  // PicoHarp: channel 0 is the sync
    for (int ch = 0; ch < info_.num_channels; ++ch) {
      int rate = 0;
      UMBRA_RETURN_IF_ERROR(Check(api_.GetCountRate(o_.device_index, ch + first, &rate), "GetCountRate"));
      r.channel_hz.push_back(rate);
    }
    return r;
  }

 private:
  template <typename F>
  Status Sym(const char* name, F** fn) {
    const std::string full = std::string(traits_.prefix) + name;
    *fn = reinterpret_cast<F*>(dlsym(lib_, full.c_str()));
    if (!*fn) return NotFoundError(fmt::format("{}: {} lacks the function {}", name_, path_, full));
    return Status::Ok();
  }

  std::string ErrorText(int code) {
    char text[64] = {0};
    if (api_.GetErrorString(text, code) < 0 || !text[0]) return fmt::format("error {}", code);
    return fmt::format("{} ({})", text, code);
  }

  Status Check(int rc, const char* call) {
    if (rc >= 0) return Status::Ok();
    return DeviceError(fmt::format("{}: {}{} failed: {}", name_, traits_.prefix, call, ErrorText(rc)));
  }

  Status Fail(int rc, const char* call, bool missing) {
    const std::string msg = fmt::format("{}: {}{} failed: {}", name_, traits_.prefix, call, ErrorText(rc));
    return missing ? NotFoundError(msg) : DeviceError(msg);
  }

  void* lib_;
  std::string path_;
  PicoQuantOptions o_;
  FamilyTraits traits_;
  std::string name_;
  Api api_;
  bool open_ = false;
  bool running_ = false;
  TaggerInfo info_;
  TaggerConfig config_;
  double resolution_ps_ = 0;
  double sync_rate_hz_ = 0;
  std::vector<unsigned> fifo_;
};

}  // namespace

Result<PicoQuantFamily> PicoQuantFamilyFromName(const std::string& name) {
  if (name == "mhlib") return PicoQuantFamily::kMultiHarp;
  if (name == "hhlib") return PicoQuantFamily::kHydraHarp;
  if (name == "phlib") return PicoQuantFamily::kPicoHarp;
  return InvalidArgumentError(
      fmt::format("picoquant:{}: unknown library (expected mhlib, hhlib or phlib)", name));
}

const char* PicoQuantLibraryName(PicoQuantFamily f) {
  switch (f) {
    case PicoQuantFamily::kMultiHarp:
      return "mhlib";
    case PicoQuantFamily::kHydraHarp:
      return "hhlib";
    case PicoQuantFamily::kPicoHarp:
      return "phlib";
  }
  return "?";
}

std::vector<std::string> PicoQuantLibraryCandidates(PicoQuantFamily f) {
  switch (f) {
    case PicoQuantFamily::kMultiHarp:
      return {"libmhlib.so", "mhlib.so", "/opt/picoquant/mhlib/libmhlib.so",
              "/usr/local/lib64/mhlib/libmhlib.so"};
    case PicoQuantFamily::kHydraHarp:
      return {"libhhlib.so", "hhlib.so", "/opt/picoquant/hhlib/libhhlib.so",
              "/usr/local/lib64/hh400/hhlib.so"};
    case PicoQuantFamily::kPicoHarp:
      return {"libphlib.so", "phlib.so", "/opt/picoquant/phlib/libphlib.so",
              "/usr/local/lib64/ph300/phlib.so"};
  }
  return {};
}

std::string FindPicoQuantLibrary(PicoQuantFamily f) {
  for (const std::string& path : PicoQuantLibraryCandidates(f)) {
    if (void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      dlclose(h);
      return path;
    }
  }
  return "";
}

Result<std::unique_ptr<TimeTagger>> OpenPicoQuantTagger(const PicoQuantOptions& o) {
  if (o.device_index < 0 || o.device_index > 7)
    return InvalidArgumentError(fmt::format("picoquant:{}: device {} is outside 0..7",
                                            PicoQuantLibraryName(o.family), o.device_index));
  std::vector<std::string> candidates = o.library_path.empty() ? PicoQuantLibraryCandidates(o.family)
                                                               : std::vector<std::string>{o.library_path};
  void* lib = nullptr;
  std::string path, errors;
  for (const std::string& c : candidates) {
    lib = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (lib) {
      path = c;
      break;
    }
    const char* e = dlerror();
    errors += fmt::format("{}{}", errors.empty() ? "" : "; ", e ? e : c);
  }
  if (!lib)
    return NotFoundError(
        fmt::format("picoquant:{}: vendor library not found ({}); install PicoQuant's {} or give lib=PATH",
                    PicoQuantLibraryName(o.family), errors, PicoQuantLibraryName(o.family)));
  auto tagger = std::make_unique<PicoQuantTagger>(lib, path, o);
  UMBRA_RETURN_IF_ERROR(tagger->Bind());
  UMBRA_RETURN_IF_ERROR(tagger->OpenAndInitialize(TaggerMode::kT3));
  return std::unique_ptr<TimeTagger>(std::move(tagger));
}

Backend PicoQuantTaggerBackend() {
  return {
      .kind = DeviceKind::kTagger,
      .scheme = "picoquant",
      .summary =
          "PicoQuant MultiHarp / HydraHarp / PicoHarp through mhlib / hhlib / phlib (loaded at run time)",
      .example = "picoquant:mhlib?device=0",
      .capabilities = {IntSetting("device", "", 0, 7, "0", "device index of the vendor library"),
                       TextSetting("lib", "", "path of the vendor library (default: installer locations)")},
      .open_tagger = [](const ConnectionString& c, const Settings& s,
                        DeviceContext&) -> Result<std::unique_ptr<TimeTagger>> {
        UMBRA_ASSIGN_OR_RETURN(PicoQuantFamily family, PicoQuantFamilyFromName(c.target));
        PicoQuantOptions o;
        o.family = family;
        o.device_index = s.integer("device");
        o.library_path = s.text("lib");
        return OpenPicoQuantTagger(o);
      },
  };
}

}  // namespace umbra::drivers
