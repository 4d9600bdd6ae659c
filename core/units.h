// Physical constants and unit conversions. Umbra computes in SI (metres, seconds); names carry the unit
// (`bin_width_s`, `path_start_m`, `sigma_ps`) wherever a value is not in SI.
#pragma once

namespace umbra {

inline constexpr double kSpeedOfLight = 299792458.0;  // m/s
inline constexpr double kPi = 3.14159265358979323846;

inline constexpr double kPicosecond = 1e-12;
inline constexpr double kNanosecond = 1e-9;

// Optical path length travelled by light in `seconds`, and back.
inline constexpr double SecondsToMetres(double seconds) { return seconds * kSpeedOfLight; }
inline constexpr double MetresToSeconds(double metres) { return metres / kSpeedOfLight; }
inline constexpr double PicosecondsToSeconds(double ps) { return ps * kPicosecond; }
inline constexpr double SecondsToPicoseconds(double s) { return s / kPicosecond; }

}  // namespace umbra
