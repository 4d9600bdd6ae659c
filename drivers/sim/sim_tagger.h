// The simulated time tagger
// (`sim:scene=PATH.ply|builtin:NAME[,seed=N][,speed=max|FACTOR][,sensor=MODEL.json]`): the T2/T3 record
// stream a MultiHarp-like tagger would deliver while the simulated galvo scans the wall. For each beam state
// of the bench (a settled scan point, or the laser blanked while the mirror moves) the point's transient is
// rendered by the forward model (sim/transient_renderer.h) and its detections are drawn pulse by pulse by the
// sensor model's photon sampler (sim/photon_sampler.h: IRF jitter, dark counts, background, afterpulsing,
// dead time); markers posted by the galvo and the overflow records of the layout are merged in time order and
// encoded by core/tttr. Time is the bench clock: a manual clock for speed=max, real time scaled by FACTOR
// otherwise. The same seed and call sequence give the same records bit for bit; a scan point's detections
// depend only on (seed, its wall points, how often it was visited). The time axis is rectified: t = 0 when
// the light leaves the laser's wall point (no wall legs).
#pragma once

#include <memory>
#include <string>

#include "core/sensor_model.h"
#include "drivers/backend.h"
#include "drivers/sim/sim_optical_bench.h"
#include "drivers/time_tagger.h"

namespace umbra::drivers {

struct SimTaggerOptions {
  std::string scene = "builtin:T";  // a .ply / .obj in wall coordinates, or builtin:NAME (sim/scenes.h)
  double scene_depth_m = 0.5;       // built-in scenes: distance from the wall
  double scene_size_m = 0.5;        // built-in scenes: extent
  std::uint64_t seed = 0;
  std::string sensor_path;  // sensor model JSON; empty: the SensorModel defaults
  // Expected signal photons per laser pulse at the wall centre (confocal); every point is scaled alike.
  double signal_per_pulse = 0.02;
  double resolution_ps = 4.0;                  // base resolution (T2 tag unit, T3 dtime unit at binning 0)
  std::int64_t max_pulses_per_read = 1 << 24;  // one ReadRecords generates at most this many pulses
  Status Validate() const;
};

// Opens the scene and the sensor model; the tagger runs on `bench`'s clock.
Result<std::unique_ptr<TimeTagger>> OpenSimTagger(const SimTaggerOptions& options,
                                                  std::shared_ptr<SimOpticalBench> bench);

// The clock of a simulation at `speed` (the sim tagger's setting): "max" gives a manual clock (as fast as
// possible), a factor > 0 real time scaled by it (1: the system clock). Errors name `connection`.
Result<std::shared_ptr<Clock>> SimClockForSpeed(const std::string& connection, const std::string& speed);

// The registry entry of `sim:` taggers (drivers/registry.cpp).
Backend SimTaggerBackend();

}  // namespace umbra::drivers
