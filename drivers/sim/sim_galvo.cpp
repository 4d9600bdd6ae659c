#include "drivers/sim/sim_galvo.h"

#include <fmt/format.h>

#include <cmath>

namespace umbra::drivers {

namespace {
// Critically damped second-order step response 1 - (1 + u) e^-u reaches 1 - 1e-3 at u = 9.2334.
constexpr double kSettleU = 9.233413476;
}  // namespace

Status SimGalvoOptions::Validate() const {
  if (!(settle_ms >= 0.0))
    return InvalidArgumentError(fmt::format("sim galvo: settle_ms {} must be >= 0", settle_ms));
  if (!(limit_deg > 0.0))
    return InvalidArgumentError(fmt::format("sim galvo: limit_deg {} must be > 0", limit_deg));
  return Status::Ok();
}

SimGalvo::SimGalvo(const SimGalvoOptions& options, std::shared_ptr<SimOpticalBench> bench)
    : options_(options), bench_(std::move(bench)) {
  move_time_s_ = bench_->clock().NowSeconds();
}

std::string SimGalvo::Describe() const {
  return fmt::format("sim {}galvo (settle {} ms)", options_.role == SimGalvoRole::kDetect ? "detection " : "",
                     options_.settle_ms);
}

GalvoLimits SimGalvo::limits() const {
  const double l = options_.limit_deg;
  return {-l, l, -l, l};
}

MirrorAngles SimGalvo::PositionAt(double t) const {
  const double dt = t - move_time_s_;
  if (settled_ || settle_s() <= 0.0 || dt >= settle_s()) return target_;
  const double u = std::max(dt, 0.0) / (settle_s() / kSettleU);
  const double remaining = (1.0 + u) * std::exp(-u);
  return {target_.x_deg + (start_.x_deg - target_.x_deg) * remaining,
          target_.y_deg + (start_.y_deg - target_.y_deg) * remaining};
}

Status SimGalvo::MoveToAngles(const MirrorAngles& target) {
  UMBRA_RETURN_IF_ERROR(CheckLimits(target));
  const double now = bench_->clock().NowSeconds();
  start_ = PositionAt(now);
  target_ = target;
  move_time_s_ = now;
  settled_ = false;
  if (options_.role == SimGalvoRole::kDetect) {
    bench_->SensorMoving(now);
  } else {
    bench_->BeamMoving(now);
  }
  return Status::Ok();
}

Status SimGalvo::WaitSettled() {
  Clock& clock = bench_->clock();
  const double left = move_time_s_ + settle_s() - clock.NowSeconds();
  if (left > 0) clock.SleepFor(left);
  settled_ = true;  // whatever the rounding of move time + settle time
  const Eigen::Vector3d point = geometry().AnglesToWall(target_);
  if (options_.role == SimGalvoRole::kDetect) {
    bench_->SensorSettled(point, clock.NowSeconds());
  } else {
    bench_->BeamSettled(point, clock.NowSeconds());
  }
  return Status::Ok();
}

Result<MirrorAngles> SimGalvo::ReadPosition() { return PositionAt(bench_->clock().NowSeconds()); }

Status SimGalvo::Park() {
  UMBRA_RETURN_IF_ERROR(MoveToAngles({0.0, 0.0}));
  return WaitSettled();
}

Status SimGalvo::EmitMarker(int channel) {
  if (channel < 1 || channel > 4)
    return InvalidArgumentError(fmt::format("{}: marker channel {} is outside 1..4", Describe(), channel));
  bench_->PostMarker(channel, bench_->clock().NowSeconds());
  return Status::Ok();
}

Backend SimGalvoBackend() {
  return {
      .kind = DeviceKind::kGalvo,
      .scheme = "sim",
      .summary = "simulated galvo: critically damped step response, a marker per point",
      .example = "sim,settle_ms=1",
      .capabilities = {RealSetting("settle_ms", "ms", 0, 1000, "1", "time to settle within 1e-3 of a step"),
                       RealSetting("limit_deg", "deg", 0.1, 90, "20", "+- optical limit on both axes"),
                       ChoiceSetting("role", "laser", {"laser", "detect"},
                                     "what the mirror steers: the laser, or the SPAD's view (non-confocal "
                                     "detection)")},
      .open_galvo = [](const ConnectionString&, const Settings& s,
                       DeviceContext& ctx) -> Result<std::unique_ptr<GalvoScanner>> {
        SimGalvoOptions o;
        o.settle_ms = s.number("settle_ms");
        o.limit_deg = s.number("limit_deg");
        o.role = s.text("role") == "detect" ? SimGalvoRole::kDetect : SimGalvoRole::kLaser;
        UMBRA_RETURN_IF_ERROR(o.Validate());
        ctx.Bench();
        return std::unique_ptr<GalvoScanner>(std::make_unique<SimGalvo>(o, ctx.bench));
      },
  };
}

}  // namespace umbra::drivers
