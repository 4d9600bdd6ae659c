#include "calibration/recordings.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "acquisition/ptu_file.h"
#include "core/capture_io.h"
#include "core/file_head.h"
#include "core/mat_file.h"
#include "core/median.h"
#include "core/tttr/event_codec.h"

namespace umbra::calibration {

namespace {

bool IsPtu(const std::string& path) { return ReadFileHead(path, 8) == std::string("PQTTTR\0\0", 8); }

// Calls `photon(event)` for every photon record of the file.
template <typename F>
Status ForEachPhoton(acquisition::PtuReader& reader, F&& photon) {
  tttr::EventDecoder decoder(reader.info().format);
  std::vector<std::uint32_t> buffer(1 << 16);
  while (true) {
    UMBRA_ASSIGN_OR_RETURN(const size_t n, reader.Read(buffer));
    if (n == 0) break;
    const size_t used =
        decoder.Decode(std::span<const std::uint32_t>(buffer.data(), n), [&](const tttr::Event& e) {
          if (e.kind == tttr::RecordKind::kPhoton) photon(e);
        });
    if (used != n)
      return FormatError(
          fmt::format("{}: invalid record {}", reader.info().path, reader.next_record() - n + used));
  }
  return Status::Ok();
}

// The channel with the most photons (when `channel` < 0), after one pass.
Result<int> PickChannel(acquisition::PtuReader& reader, int channel) {
  if (channel >= 0) return channel;
  std::map<int, std::uint64_t> counts;
  UMBRA_RETURN_IF_ERROR(ForEachPhoton(reader, [&](const tttr::Event& e) { ++counts[e.channel]; }));
  UMBRA_RETURN_IF_ERROR(reader.Rewind());
  if (counts.empty())
    return InvalidArgumentError(reader.info().path + ": too few counts: the file holds no photons");
  return std::max_element(counts.begin(), counts.end(), [](auto& a, auto& b) { return a.second < b.second; })
      ->first;
}

// The first counts* variable of a jitter histogram .mat (empty for any other file).
std::string JitterCountsVariable(const std::string& path) {
  if (path.size() < 4 || path.substr(path.size() - 4) != ".mat") return "";
  auto vars = ListMatVariables(path);
  if (!vars.ok()) return "";
  for (const std::string& v : *vars)
    if (v.rfind("counts", 0) == 0) return v;
  return "";
}

}  // namespace

Result<DetectionTimes> ReadT2DetectionTimes(const std::string& path, int channel) {
  if (!IsPtu(path))
    return InvalidArgumentError(path +
                                ": not a PTU file; this calibration needs a T2 photon stream (.ptu) "
                                "recorded under steady light (or with the laser off for dark counts)");
  UMBRA_ASSIGN_OR_RETURN(auto reader, acquisition::PtuReader::Open(path));
  if (reader->info().is_t3())
    return InvalidArgumentError(
        path +
        ": a T3 recording, where a T2 one is needed: T3 keeps one sync-relative time per photon of a "
        "pulsed measurement; record the inter-arrival times in T2 mode under steady light");
  DetectionTimes d;
  UMBRA_ASSIGN_OR_RETURN(d.channel, PickChannel(*reader, channel));
  const double unit_ps = reader->info().global_resolution_s * 1e12;
  d.resolution_ps = unit_ps;
  UMBRA_RETURN_IF_ERROR(ForEachPhoton(*reader, [&](const tttr::Event& e) {
    if (e.channel == d.channel) d.times_ps.push_back(static_cast<double>(e.time) * unit_ps);
  }));
  if (!std::is_sorted(d.times_ps.begin(), d.times_ps.end()))
    return FormatError(path + ": photon times of channel " + std::to_string(d.channel) + " are not in order");
  return d;
}

bool IsT3Recording(const std::string& path) {
  if (!IsPtu(path)) return false;
  auto reader = acquisition::PtuReader::Open(path);
  return reader.ok() && (*reader)->info().is_t3();
}

Result<PeriodHistogram> ReadT3PeriodHistogram(const std::string& path, int channel) {
  UMBRA_ASSIGN_OR_RETURN(auto reader, acquisition::PtuReader::Open(path));
  if (!reader->info().is_t3())
    return InvalidArgumentError(path + ": a T2 recording, where a T3 one is needed");
  PeriodHistogram h;
  UMBRA_ASSIGN_OR_RETURN(h.channel, PickChannel(*reader, channel));
  h.bin_width_ps = reader->info().resolution_s * 1e12;
  h.period_ps = reader->info().global_resolution_s * 1e12;
  if (!(h.bin_width_ps > 0) || !(h.period_ps >= h.bin_width_ps))
    return FormatError(path + ": the header's resolutions do not give a sync period");
  h.counts.assign(static_cast<size_t>(std::ceil(h.period_ps / h.bin_width_ps - 1e-9)), 0.0);
  std::uint64_t last_sync = 0;
  UMBRA_RETURN_IF_ERROR(ForEachPhoton(*reader, [&](const tttr::Event& e) {
    if (e.channel != h.channel) return;
    if (e.dtime < h.counts.size()) h.counts[e.dtime] += 1.0;
    last_sync = std::max<std::uint64_t>(last_sync, e.time);
  }));
  h.pulses = static_cast<double>(last_sync + 1);
  return h;
}

MeasuredHistogram CutAroundPeak(const MeasuredHistogram& h, double before, double after) {
  const size_t n = h.counts.size();
  if (n < 3) return h;
  const double floor_level = Median(h.counts);
  const size_t peak = std::max_element(h.counts.begin(), h.counts.end()) - h.counts.begin();
  const double half = 0.5 * (h.counts[peak] + floor_level);
  size_t lo = peak, hi = peak;
  while (lo > 0 && h.counts[lo] > half) --lo;
  while (hi + 1 < n && h.counts[hi] > half) ++hi;
  const double fwhm_bins = std::max<double>(hi - lo, 1);
  const size_t a = static_cast<size_t>(std::max(0.0, peak - before * fwhm_bins));
  const size_t b = static_cast<size_t>(std::min<double>(n, peak + after * fwhm_bins + 1));
  MeasuredHistogram out;
  out.what = h.what;
  out.times_ps.assign(h.times_ps.begin() + a, h.times_ps.begin() + b);
  out.counts.assign(h.counts.begin() + a, h.counts.begin() + b);
  return out;
}

Result<MeasuredHistogram> ReadIrfHistogram(const std::string& path) {
  MeasuredHistogram h;
  if (IsPtu(path)) {
    UMBRA_ASSIGN_OR_RETURN(auto reader, acquisition::PtuReader::Open(path));
    if (!reader->info().is_t3())
      return InvalidArgumentError(path +
                                  ": a T2 recording; the IRF needs a T3 recording (microtimes against "
                                  "the laser sync) of a direct reflection");
    UMBRA_ASSIGN_OR_RETURN(const int channel, PickChannel(*reader, -1));
    std::vector<double> counts;
    UMBRA_RETURN_IF_ERROR(ForEachPhoton(*reader, [&](const tttr::Event& e) {
      if (e.channel != channel) return;
      if (e.dtime >= counts.size()) counts.resize(e.dtime + 1, 0.0);
      counts[e.dtime] += 1.0;
    }));
    const double step = reader->info().resolution_s * 1e12;
    h.counts = counts;
    for (size_t k = 0; k < counts.size(); ++k) h.times_ps.push_back((k + 0.5) * step);
    h.what = fmt::format("T3 microtimes of channel {}", channel);
  } else if (const std::string counts_name = JitterCountsVariable(path); !counts_name.empty()) {
    UMBRA_ASSIGN_OR_RETURN(const std::vector<std::string> vars, ListMatVariables(path));
    const std::string t_name = "t" + counts_name.substr(6);
    if (std::find(vars.begin(), vars.end(), t_name) == vars.end())
      return InvalidArgumentError(path + ": has " + counts_name + " but no " + t_name + " (times in ps)");
    UMBRA_ASSIGN_OR_RETURN(const MatArray counts, ReadMatArray(path, counts_name));
    UMBRA_ASSIGN_OR_RETURN(const MatArray t, ReadMatArray(path, t_name));
    if (counts.numel() != t.numel() || counts.numel() < 8)
      return InvalidArgumentError(
          fmt::format("{}: {} has {} values and {} has {}; an IRF needs >= 8 matching", path, counts_name,
                      counts.numel(), t_name, t.numel()));
    h.counts = counts.values;
    h.times_ps = t.values;
    // Times in seconds (as jitter.mat stores them: a span of nanoseconds) or in ps.
    const auto [lo, hi] = std::minmax_element(t.values.begin(), t.values.end());
    const bool seconds = *hi - *lo < 1e-3;
    if (seconds)
      for (double& v : h.times_ps) v *= 1e12;
    h.what =
        fmt::format("measured jitter histogram {} ({} in {})", counts_name, t_name, seconds ? "s" : "ps");
  } else {
    UMBRA_ASSIGN_OR_RETURN(const Capture c, ReadCapture(path));
    const int n = c.time.bins;
    h.counts.assign(n, 0.0);
    const bool raw = c.histograms.empty();
    for (int m = 0; m < c.num_measurements(); ++m)
      for (int b = 0; b < n; ++b)
        h.counts[b] += raw ? c.raw_counts[static_cast<size_t>(m) * n + b] : c.histogram(m)[b];
    for (int b = 0; b < n; ++b)
      h.times_ps.push_back((c.time.start_s + (b + 0.5) * c.time.bin_width_s) * 1e12);
    h.what = fmt::format("direct return summed over {} points", c.num_measurements());
  }
  return CutAroundPeak(h, 4.0, 12.0);
}

}  // namespace umbra::calibration
