// PNG images a person looks at (DESIGN.md section 3), through libpng, and the colour maps figures use
// (core/figure.h draws them). Writes are atomic.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/status.h"

namespace umbra {

enum class Colormap { kGray, kViridis, kInferno, kCoolWarm };

using Rgb8 = std::array<std::uint8_t, 3>;
// The colour of t in [0, 1] (clamped) on `map`; NaN pixels are drawn in NanRgb(), a neutral blue-grey.
Rgb8 ColormapRgb(Colormap map, double t);
Rgb8 NanRgb();

// Writes 8-bit RGB pixels, rgb.size() == 3 * width * height, row-major, row 0 at the top.
Status WritePngRgb(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);

}  // namespace umbra
