// The median of a set of values, as the suite uses it everywhere (robust floors, typical sizes, errors):
// the element at index size / 2 of the sorted values, i.e. for an even count the upper of the two middle
// ones (no averaging: the median is one of the values). An empty set gives T{}.
#pragma once

#include <algorithm>
#include <span>
#include <vector>

namespace umbra {

// Reorders `values` (partially sorts them around the middle) and returns their median.
template <typename T>
T MedianInPlace(std::span<T> values) {
  if (values.empty()) return T{};
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

template <typename T>
T Median(std::vector<T> values) {
  return MedianInPlace(std::span<T>(values));
}

template <typename T>
T Median(std::span<const T> values) {
  return Median(std::vector<T>(values.begin(), values.end()));
}

}  // namespace umbra
