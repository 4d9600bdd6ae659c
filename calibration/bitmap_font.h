// A 5x7 pixel font for the labels of calibration plots (digits, lower-case letters, a few signs): enough
// for axis labels with units, without a font library.
#pragma once

#include <array>

namespace umbra::calibration {

// Rows of the glyph of `c` (top first, bit 4 = leftmost pixel); a blank glyph for characters it lacks
// (upper-case letters are drawn as lower-case).
const std::array<unsigned char, 7>& Glyph(char c);

}  // namespace umbra::calibration
