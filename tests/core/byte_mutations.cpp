#include "tests/core/byte_mutations.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

namespace umbra::testing {

std::string MutateBytes(std::string b, std::mt19937_64& rng, const ByteRanges& ranges) {
  const int n = 1 + static_cast<int>(rng() % 4);
  for (int i = 0; i < n && !b.empty(); ++i) {
    size_t at = rng() % b.size();
    if (!ranges.empty()) {
      const auto& [first, size] = ranges[rng() % ranges.size()];
      at = std::min(b.size() - 1, first + rng() % std::max<size_t>(size, 1));
    }
    switch (rng() % 6) {
      case 0:  // flip a byte
        b[at] = static_cast<char>(b[at] ^ (1 + rng() % 255));
        break;
      case 1:  // truncate
        b.resize(at);
        break;
      case 2:    // a 32-bit field set to an extreme
      case 3: {  // (sizes, counts, dimensions live in such fields)
        if (at + 4 > b.size()) break;
        static const std::uint32_t kExtremes[] = {0, 1, 0x7FFFFFFF, 0x80000000u, 0xFFFFFFFFu, 0x00100000};
        const std::uint32_t v = kExtremes[rng() % 6];
        std::memcpy(b.data() + at, &v, 4);
        break;
      }
      case 4:  // a 64-bit double set to NaN, Inf or 1e300
      {
        if (at + 8 > b.size()) break;
        static const double kValues[] = {std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::infinity(), 1e300, -1e300};
        std::memcpy(b.data() + at, &kValues[rng() % 4], 8);
        break;
      }
      default: {  // splice a copy of another part over this one
        const size_t from = rng() % b.size(),
                     len = std::min<size_t>(rng() % 64, b.size() - std::max(at, from));
        std::memmove(b.data() + at, b.data() + from, len);
        break;
      }
    }
  }
  return b;
}

}  // namespace umbra::testing
