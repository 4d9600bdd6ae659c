#include "drivers/sim/sim_tagger.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/tttr/event_codec.h"
#include "core/tttr/record_codec.h"
#include "core/units.h"
#include "sim/photon_sampler.h"
#include "sim/rng.h"
#include "sim/scenes.h"
#include "sim/transient_renderer.h"

namespace umbra::drivers {

namespace {

// SplitMix64's output for state `x` (sim/rng.h): decorrelates the seeds of the per-state photon streams.
std::uint64_t Mix(std::uint64_t x) { return sim::SplitMix64(x); }

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

using PointKey = std::array<double, 6>;

PointKey Key(const BeamState& s) {
  return {s.laser_point.x(),  s.laser_point.y(),  s.laser_point.z(),
          s.sensor_point.x(), s.sensor_point.y(), s.sensor_point.z()};
}

// Times from the clock are differences of large doubles (seconds since the clock's start): within this
// fraction of a pulse of a pulse boundary they count as on it, so the rounding of hours of (virtual) time
// cannot move a read or a beam change by a pulse, and the stream depends only on the clock's readings
// relative to the start.
constexpr double kPulseSnap = 1e-3;

// One event before encoding, ordered by its absolute time in base-resolution units.
struct Pending {
  std::int64_t key = 0;
  tttr::Event event;
};

class SimTagger : public TimeTagger {
 public:
  SimTagger(const SimTaggerOptions& o, std::shared_ptr<SimOpticalBench> bench, Mesh mesh, SensorModel model)
      : o_(o), bench_(std::move(bench)), mesh_(std::move(mesh)), model_(std::move(model)) {
    period_ps_ = 1e12 / model_.laser_repetition_rate_hz;
    Eigen::Vector3d lo, hi;
    mesh_.bounding_box(&lo, &hi);
    box_lo_ = lo, box_hi_ = hi;
  }

  Status Init() {
    // Photons per unit transport from the wall-centre reference point.
    BeamState centre;
    centre.on = true;
    UMBRA_ASSIGN_OR_RETURN(std::vector<double> transport, Render(centre, 1.0));
    double total = 0;
    for (double v : transport) total += v;
    if (!(total > 0))
      return InvalidArgumentError(
          fmt::format("sim tagger: scene '{}' returns no light to the wall centre", o_.scene));
    scale_ = o_.signal_per_pulse / total;
    return Status::Ok();
  }

  std::string Describe() const override {
    return fmt::format("sim tagger (scene {}, seed {})", o_.scene, o_.seed);
  }

  Result<TaggerInfo> Info() override {
    return TaggerInfo{"Umbra simulated time tagger", fmt::format("SIM{}", o_.seed), 1,
                      o_.resolution_ps * 1e-12};
  }

  Status Configure(const TaggerConfig& c) override {
    UMBRA_RETURN_IF_ERROR(c.Validate().WithContext(Describe()));
    if (running_) return InvalidArgumentError(Describe() + ": cannot configure while a measurement runs");
    config_ = c;
    format_ = *tttr::FindRecordFormat(record_type());
    return PrepareT3Encoding();
  }

  uint32_t record_type() const override {
    return config_.mode == TaggerMode::kT2 ? tttr::kGenericT2 : tttr::kGenericT3;
  }
  double resolution_s() const override { return unit_ps() * 1e-12; }
  double global_resolution_s() const override {
    return config_.mode == TaggerMode::kT2 ? o_.resolution_ps * 1e-12
                                           : period_ps_ * config_.sync_divider * 1e-12;
  }

  Status Start() override {
    if (running_) return Status::Ok();
    running_ = true;
    start_s_ = bench_->clock().NowSeconds();
    next_pulse_ = 0;
    encoder_ = std::make_unique<tttr::EventEncoder>(format_);
    history_cursor_ = bench_->BeamHistory(0).size();
    state_ = bench_->beam();
    state_pulse_ = 0;
    sampler_.reset();
    pending_markers_.clear();
    markers_.clear();
    bench_->TakeMarkers();  // markers before the start are not recorded
    return Status::Ok();
  }

  Status Stop() override {
    running_ = false;
    return Status::Ok();
  }

  Status ReadRecords(std::vector<uint32_t>* records) override {
    if (!running_) return Status::Ok();
    const double now_s = bench_->clock().NowSeconds() - start_s_;
    const std::int64_t end_pulse =
        std::min<std::int64_t>(std::int64_t(std::floor(now_s * 1e12 / period_ps_ + kPulseSnap)),
                               next_pulse_ + o_.max_pulses_per_read);
    if (end_pulse <= next_pulse_) return Status::Ok();
    std::vector<BeamState> changes = bench_->BeamHistory(history_cursor_);
    for (const MarkerEvent& m : bench_->TakeMarkers()) pending_markers_.push_back(m);
    const double end_ps = double(end_pulse) * period_ps_;
    UMBRA_RETURN_IF_ERROR(QueueMarkers(end_ps));
    records->reserve(records->size() + size_t(double(end_pulse - next_pulse_) * LastPhotonsPerPulse()) + 64);

    size_t used = 0;
    while (next_pulse_ < end_pulse) {
      // A state change at time t applies from the first pulse starting at or after t.
      while (used < changes.size() && FirstPulse(changes[used]) <= next_pulse_) {
        state_ = changes[used++];
        state_pulse_ = next_pulse_;
        sampler_.reset();
      }
      const std::int64_t until =
          used < changes.size() ? std::min(end_pulse, FirstPulse(changes[used])) : end_pulse;
      if (Status s = Sample(until - next_pulse_, records); !s.ok()) return s.WithContext(Describe());
      next_pulse_ = until;
    }
    history_cursor_ += used;  // later changes stay for the next call
    if (Status s = FlushMarkers(std::numeric_limits<std::int64_t>::max(), records); !s.ok())
      return s.WithContext(Describe());
    // Overflow records up to the present, as the hardware emits them while nothing else happens.
    const std::uint64_t now_units = config_.mode == TaggerMode::kT2
                                        ? std::uint64_t(end_ps / o_.resolution_ps)
                                        : std::uint64_t(end_pulse / config_.sync_divider);
    const std::uint64_t wraps = now_units / format_.wrap_period;
    if (wraps > encoder_->overflows()) {
      tttr::Event overflow;
      overflow.kind = tttr::RecordKind::kOverflow;
      overflow.overflows = wraps - encoder_->overflows();
      UMBRA_RETURN_IF_ERROR(encoder_->Append(overflow, records));
    }
    return Status::Ok();
  }

  Result<CountRates> GetCountRates() override {
    CountRates r;
    r.sync_hz = model_.laser_repetition_rate_hz / config_.sync_divider;
    const double per_pulse = sampler_ ? sampler_->photons_per_pulse() : 0.0;
    r.channel_hz.push_back(per_pulse * model_.laser_repetition_rate_hz);
    return r;
  }

 private:
  std::int64_t FirstPulse(const BeamState& change) const {
    const double t_ps = (change.since_s - start_s_) * 1e12;
    return std::max<std::int64_t>(0, std::int64_t(std::ceil(t_ps / period_ps_ - kPulseSnap)));
  }

  double unit_ps() const {
    return config_.mode == TaggerMode::kT2 ? o_.resolution_ps
                                           : o_.resolution_ps * double(1 << config_.binning);
  }

  // Expected photons per pulse in each bin of the state's render axis (transport x `scale`).
  Result<std::vector<double>> Render(const BeamState& s, double scale) {
    Capture capture;
    capture.geometry.layout = ScanLayout::kPairList;
    capture.geometry.laser_points = {s.laser_point};
    capture.geometry.sensor_points = {s.sensor_point};
    capture.geometry.laser_normals = {Eigen::Vector3d::UnitZ()};
    capture.geometry.sensor_normals = {Eigen::Vector3d::UnitZ()};
    capture.time = RenderAxis(s);
    sim::RenderOptions options;
    options.threads = 1;  // one point: the scan's parallelism is elsewhere, and results stay exact
    options.scale = scale;
    UMBRA_RETURN_IF_ERROR(sim::RenderTransients(mesh_, options, &capture).WithContext(Describe()));
    return std::vector<double>(capture.histograms.begin(), capture.histograms.end());
  }

  // Bins of the base resolution from t = 0 to the longest path through the scene's bounding box, plus the
  // IRF's reach; at most one laser period.
  TimeAxis RenderAxis(const BeamState& s) const {
    double longest_m = 0;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? box_hi_.x() : box_lo_.x(), (i & 2) ? box_hi_.y() : box_lo_.y(),
                                   (i & 4) ? box_hi_.z() : box_lo_.z());
      longest_m = std::max(longest_m, (corner - s.laser_point).norm() + (corner - s.sensor_point).norm());
    }
    const double reach_ps = SecondsToPicoseconds(MetresToSeconds(longest_m)) +
                            8 * (model_.irf.sigma_ps + model_.irf.tau_ps) + std::abs(model_.irf.offset_ps);
    TimeAxis t;
    t.bins = int(std::min(std::ceil(reach_ps / o_.resolution_ps), std::floor(period_ps_ / o_.resolution_ps)));
    t.bin_width_s = o_.resolution_ps * 1e-12;
    t.start_s = 0;
    t.includes_wall_legs = false;
    return t;
  }

  Status NewSampler() {
    std::vector<double> expected;
    std::uint64_t seed = Mix(o_.seed);
    BeamState s = state_;
    if (state_.on) {
      const PointKey key = Key(state_);
      auto it = cache_.find(key);
      if (it == cache_.end()) {
        UMBRA_ASSIGN_OR_RETURN(std::vector<double> e, Render(state_, scale_));
        it = cache_.emplace(key, std::move(e)).first;
      }
      expected = it->second;
      for (double v : key) seed = Mix(seed ^ Bits(v));
      seed = Mix(seed ^ std::uint64_t(visits_[key]++));
    } else {
      s.laser_point = s.sensor_point = Eigen::Vector3d::Zero();
      expected.assign(size_t(RenderAxis(s).bins), 0.0);  // blanked: dark counts and afterpulses only
      seed = Mix(seed ^ 0xB1A4Cull ^ std::uint64_t(dark_states_++));
    }
    sim::PhotonSamplerOptions po;
    po.seed = seed;
    po.channel = 1;
    UMBRA_ASSIGN_OR_RETURN(sim::PhotonSampler sampler,
                           sim::PhotonSampler::Create(expected, RenderAxis(s), model_, 0, po));
    sampler_ = std::make_unique<sim::PhotonSampler>(std::move(sampler));
    return Status::Ok();
  }

  // Expected detections per pulse of the current state (for reserving output), 0 before the first.
  double LastPhotonsPerPulse() const { return sampler_ ? std::min(1.0, sampler_->photons_per_pulse()) : 0.0; }

  // Moves the markers posted before `end_ps` into the time-ordered queue of markers to encode.
  Status QueueMarkers(double end_ps) {
    std::stable_sort(pending_markers_.begin(), pending_markers_.end(),
                     [](const MarkerEvent& a, const MarkerEvent& b) { return a.time_s < b.time_s; });
    size_t taken = 0;
    for (; taken < pending_markers_.size(); ++taken) {
      const MarkerEvent& m = pending_markers_[taken];
      const double t_ps = (m.time_s - start_s_) * 1e12;
      if (t_ps >= end_ps) break;
      Pending p;
      p.event.kind = tttr::RecordKind::kMarker;
      p.event.markers = std::uint16_t(1u << (m.channel - 1));
      const double t = std::max(t_ps, 0.0);
      p.key = std::int64_t(std::floor(t / o_.resolution_ps));
      p.event.time = config_.mode == TaggerMode::kT2
                         ? std::uint64_t(p.key)
                         : std::uint64_t(std::floor(t / (period_ps_ * config_.sync_divider)));
      markers_.push_back(p);
    }
    pending_markers_.erase(pending_markers_.begin(), pending_markers_.begin() + long(taken));
    return Status::Ok();
  }

  // Encodes the queued markers that come before an event at `key` (ties: the event first).
  Status FlushMarkers(std::int64_t key, std::vector<uint32_t>* records) {
    size_t n = 0;
    for (; n < markers_.size() && markers_[n].key < key; ++n)
      UMBRA_RETURN_IF_ERROR(encoder_->Append(markers_[n].event, records));
    markers_.erase(markers_.begin(), markers_.begin() + long(n));
    return Status::Ok();
  }

  // Encodes the detections of `pulses` pulses of the current state, from next_pulse_ on, with the queued
  // markers merged in by time.
  Status Sample(std::int64_t pulses, std::vector<uint32_t>* records) {
    if (!sampler_) UMBRA_RETURN_IF_ERROR(NewSampler());
    events_.clear();
    sampler_->Next(pulses, &events_);
    if (config_.mode == TaggerMode::kT3) return EncodeT3(records);
    // T2 records the (divided) sync as events too: photons and syncs merged by time, then encoded.
    std::vector<Pending>& out = t2_events_;
    out.clear();
    for (const sim::PhotonEvent& e : events_) {
      Pending p;
      p.event.kind = tttr::RecordKind::kPhoton;
      p.event.channel = photon_channel_;
      p.key = std::int64_t(
          std::floor((double(state_pulse_ + e.pulse) * period_ps_ + e.time_ps) / o_.resolution_ps));
      p.event.time = std::uint64_t(p.key);
      out.push_back(p);
    }
    const long syncs_begin = long(out.size());
    const int div = config_.sync_divider;
    for (std::int64_t pulse = next_pulse_; pulse < next_pulse_ + pulses; ++pulse) {
      if (pulse % div != 0) continue;
      Pending p;
      p.event.kind = tttr::RecordKind::kSync;
      p.key = std::int64_t(std::floor(double(pulse) * period_ps_ / o_.resolution_ps));
      p.event.time = std::uint64_t(p.key);
      out.push_back(p);
    }
    std::inplace_merge(out.begin(), out.begin() + syncs_begin, out.end(),
                       [](const Pending& a, const Pending& b) { return a.key < b.key; });
    for (const Pending& p : out) {
      if (!markers_.empty()) UMBRA_RETURN_IF_ERROR(FlushMarkers(p.key, records));
      UMBRA_RETURN_IF_ERROR(encoder_->Append(p.event, records));
    }
    return Status::Ok();
  }

  // T3 photons are encoded straight into the output: the record is the layout's photon word for this
  // channel with the dtime and the nsync (modulo the wrap period) filled in; overflows and markers go
  // through the encoder, which keeps the overflow count.
  Status EncodeT3(std::vector<uint32_t>* records) {
    const int div = config_.sync_divider;
    const double unit = unit_ps();
    const std::uint64_t wrap = format_.wrap_period;
    std::uint64_t base = encoder_->overflows() * wrap;
    // Locals: the record stores could alias the members, which would then be reloaded per photon.
    const std::int64_t first_pulse = state_pulse_;
    const double period = period_ps_, max_dtime = max_dtime_;
    const std::uint32_t photon_word = photon_word_;
    const int dtime_shift = dtime_shift_;
    for (const sim::PhotonEvent& e : events_) {
      const std::int64_t pulse = first_pulse + e.pulse;
      const double since_sync_ps = div == 1 ? e.time_ps : double(pulse % div) * period + e.time_ps;
      const double dtime = std::floor(since_sync_ps / unit);
      if (dtime > max_dtime) continue;  // beyond the T3 range: the hardware loses it too
      const std::uint64_t nsync = std::uint64_t(div == 1 ? pulse : pulse / div);
      if (!markers_.empty()) {
        const std::int64_t key =
            std::int64_t(std::floor((double(pulse) * period + e.time_ps) / o_.resolution_ps));
        UMBRA_RETURN_IF_ERROR(FlushMarkers(key, records));
        base = encoder_->overflows() * wrap;
      }
      if (nsync - base >= wrap) {
        tttr::Event overflow;
        overflow.kind = tttr::RecordKind::kOverflow;
        overflow.overflows = nsync / wrap - encoder_->overflows();
        UMBRA_RETURN_IF_ERROR(encoder_->Append(overflow, records));
        base = encoder_->overflows() * wrap;
      }
      records->push_back(photon_word | (std::uint32_t(dtime) << dtime_shift) | std::uint32_t(nsync - base));
    }
    return Status::Ok();
  }

  // The T3 photon word of the layout (nsync and dtime zero) and where dtime sits, from core/tttr's codec.
  Status PrepareT3Encoding() {
    max_dtime_ = tttr::MaxDtime(format_.layout);
    photon_channel_ = tttr::DemoChannel(format_.layout, 0);
    if (config_.mode != TaggerMode::kT3) return Status::Ok();
    tttr::RawRecord raw;
    raw.kind = tttr::RecordKind::kPhoton;
    raw.channel = std::uint8_t(tttr::ChannelField(format_.layout, photon_channel_));
    UMBRA_ASSIGN_OR_RETURN(photon_word_, tttr::EncodeRecord(format_.layout, raw));
    raw.dtime = 1;
    UMBRA_ASSIGN_OR_RETURN(const std::uint32_t with_dtime, tttr::EncodeRecord(format_.layout, raw));
    raw.dtime = 0;
    raw.time = 1;
    UMBRA_ASSIGN_OR_RETURN(const std::uint32_t with_time, tttr::EncodeRecord(format_.layout, raw));
    const std::uint32_t dtime_bit = with_dtime ^ photon_word_;
    if (std::popcount(dtime_bit) != 1 || (with_time ^ photon_word_) != 1)
      return InternalError(Describe() + ": the T3 layout does not keep nsync in the low bits");
    dtime_shift_ = std::countr_zero(dtime_bit);
    return Status::Ok();
  }

  SimTaggerOptions o_;
  std::shared_ptr<SimOpticalBench> bench_;
  Mesh mesh_;
  SensorModel model_;
  Eigen::Vector3d box_lo_, box_hi_;
  double period_ps_ = 0;
  double scale_ = 1;
  TaggerConfig config_;
  tttr::RecordFormat format_ = *tttr::FindRecordFormat(tttr::kGenericT3);
  bool running_ = false;
  double start_s_ = 0;
  std::int64_t next_pulse_ = 0;
  std::unique_ptr<tttr::EventEncoder> encoder_;
  size_t history_cursor_ = 0;
  BeamState state_;
  std::int64_t state_pulse_ = 0;
  std::unique_ptr<sim::PhotonSampler> sampler_;
  std::vector<sim::PhotonEvent> events_;
  std::vector<Pending> t2_events_;            // T2: photons and syncs of one state, reused
  std::vector<MarkerEvent> pending_markers_;  // posted, not yet generated up to
  std::vector<Pending> markers_;              // generated up to, waiting for their place in the stream
  std::uint32_t photon_word_ = 0;             // T3 photon record with nsync = dtime = 0
  int dtime_shift_ = 0;
  std::uint32_t max_dtime_ = 0;
  int photon_channel_ = 1;
  std::map<PointKey, std::vector<double>> cache_;
  std::map<PointKey, int> visits_;
  int dark_states_ = 0;
};

}  // namespace

Status SimTaggerOptions::Validate() const {
  if (scene.empty())
    return InvalidArgumentError("sim tagger: no scene (scene=PATH.ply or scene=builtin:NAME)");
  if (!(signal_per_pulse >= 0 && signal_per_pulse <= 1))
    return InvalidArgumentError(
        fmt::format("sim tagger: signal_per_pulse {} is outside [0, 1]", signal_per_pulse));
  if (!(resolution_ps > 0)) return InvalidArgumentError("sim tagger: resolution_ps must be positive");
  if (max_pulses_per_read < 1) return InvalidArgumentError("sim tagger: max_pulses_per_read must be >= 1");
  return Status::Ok();
}

Result<std::unique_ptr<TimeTagger>> OpenSimTagger(const SimTaggerOptions& o,
                                                  std::shared_ptr<SimOpticalBench> bench) {
  UMBRA_RETURN_IF_ERROR(o.Validate());
  sim::SceneOptions scene_options;
  scene_options.depth_m = o.scene_depth_m;
  scene_options.size_m = o.scene_size_m;
  UMBRA_ASSIGN_OR_RETURN(Mesh mesh, sim::MakeScene(o.scene, scene_options));
  SensorModel model;
  if (!o.sensor_path.empty()) {
    UMBRA_ASSIGN_OR_RETURN(model, ReadSensorModelFile(o.sensor_path));
  }
  UMBRA_RETURN_IF_ERROR(model.Validate().WithContext("sim tagger sensor model"));
  auto tagger = std::make_unique<SimTagger>(o, std::move(bench), std::move(mesh), std::move(model));
  UMBRA_RETURN_IF_ERROR(tagger->Init());
  UMBRA_RETURN_IF_ERROR(tagger->Configure(TaggerConfig()));
  return std::unique_ptr<TimeTagger>(std::move(tagger));
}

Result<std::shared_ptr<Clock>> SimClockForSpeed(const std::string& connection, const std::string& speed) {
  if (speed == "max") return std::shared_ptr<Clock>(std::make_shared<ManualClock>());
  char* end = nullptr;
  const double factor = std::strtod(speed.c_str(), &end);
  if (speed.empty() || *end != '\0' || !(factor > 0) || !std::isfinite(factor))
    return InvalidArgumentError(fmt::format(
        "{}: setting 'speed': expected max or a positive real-time factor, got '{}'", connection, speed));
  if (factor == 1.0) return MakeSystemClock();
  return std::shared_ptr<Clock>(std::make_shared<ScaledClock>(factor));
}

Backend SimTaggerBackend() {
  return {
      .kind = DeviceKind::kTagger,
      .scheme = "sim",
      .summary =
          "simulated time tagger: generic T3/T2 records rendered from a hidden scene and the sensor model",
      .example = "sim:scene=builtin:T,seed=1,speed=max",
      .capabilities =
          {TextSetting("scene", "builtin:T", "PATH.ply / PATH.obj in wall coordinates, or builtin:NAME"),
           RealSetting("depth_m", "m", 0.01, 100, "0.5", "built-in scenes: distance from the wall"),
           RealSetting("size_m", "m", 0.01, 100, "0.5", "built-in scenes: extent"),
           IntSetting("seed", "", 0, 4294967295.0, "0", "random seed: the same seed gives the same records"),
           TextSetting("speed", "max", "max (manual clock, as fast as possible) or a real-time factor"),
           TextSetting("sensor", "", "sensor model JSON (default: the SensorModel defaults)"),
           RealSetting("signal_per_pulse", "photons", 0, 1, "0.02",
                       "expected signal photons per pulse at the wall centre"),
           RealSetting("resolution_ps", "ps", 0.1, 1000, "4",
                       "base resolution (T2 tag unit, T3 bin at binning 0)")},
      .open_tagger = [](const ConnectionString& c, const Settings& s,
                        DeviceContext& ctx) -> Result<std::unique_ptr<TimeTagger>> {
        UMBRA_ASSIGN_OR_RETURN(std::shared_ptr<Clock> clock, SimClockForSpeed(c.text, s.text("speed")));
        if (!ctx.clock && !ctx.bench) ctx.clock = std::move(clock);
        SimTaggerOptions o;
        o.scene = s.text("scene");
        o.scene_depth_m = s.number("depth_m");
        o.scene_size_m = s.number("size_m");
        o.seed = std::uint64_t(std::stoull(s.text("seed")));
        o.sensor_path = s.text("sensor");
        o.signal_per_pulse = s.number("signal_per_pulse");
        o.resolution_ps = s.number("resolution_ps");
        ctx.Bench();
        return OpenSimTagger(o, ctx.bench);
      },
  };
}

}  // namespace umbra::drivers
