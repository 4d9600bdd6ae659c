#include "core/image.h"

#include <fmt/format.h>

namespace umbra {

Status Image::Validate(const std::string& path) const {
  if (width <= 0 || height <= 0)
    return InvalidArgumentError(fmt::format("{}: image size {}x{} must be positive", path, width, height));
  if (pixels.size() != static_cast<size_t>(width) * height)
    return InvalidArgumentError(
        fmt::format("{}: {} pixels for a {}x{} image", path, pixels.size(), width, height));
  return Status::Ok();
}

}  // namespace umbra
