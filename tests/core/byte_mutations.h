// Seeded mutations of good files for the replay tests of the readers (issue 18): byte flips, truncations,
// 32-bit fields set to extremes, doubles set to NaN/Inf/1e300, spliced copies.
#pragma once

#include <cstddef>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace umbra::testing {

// Byte ranges (first, size) a mutation may touch; empty: the whole file.
using ByteRanges = std::vector<std::pair<size_t, size_t>>;

// One to four mutations of `bytes` inside `ranges`.
std::string MutateBytes(std::string bytes, std::mt19937_64& rng, const ByteRanges& ranges = {});

}  // namespace umbra::testing
