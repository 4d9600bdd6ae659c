// Image: a single-channel float raster (depth maps, projections, streak images) written as EXR or PNG.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace umbra {

struct Image {
  int width = 0, height = 0;
  std::vector<float> pixels;  // row-major, row 0 at top: pixels[y * width + x]

  float& at(int x, int y) { return pixels[static_cast<size_t>(y) * width + x]; }
  float at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
  static Image Zeros(int w, int h) {
    return Image{w, h, std::vector<float>(static_cast<size_t>(w) * h, 0.0f)};
  }
  // A positive size that matches the pixels; errors name `path`, the file it is about to be written to.
  Status Validate(const std::string& path) const;
};

}  // namespace umbra
