// EXR for numeric images (depth maps, ...), through OpenEXR 3: one float channel.
#pragma once

#include <string>

#include "core/image.h"
#include "core/status.h"

namespace umbra {

// Writes one 32-bit float channel named "Z" (NaN kept); atomic.
Status WriteExr(const std::string& path, const Image& image);

// Reads a single float channel: "Z", or else "Y"; errors when the file has neither.
Result<Image> ReadExr(const std::string& path);

}  // namespace umbra
