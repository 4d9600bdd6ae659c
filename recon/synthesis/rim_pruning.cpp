#include "recon/synthesis/rim_pruning.h"

#include <algorithm>
#include <vector>

namespace umbra::recon::synthesis {

Result<int> PruneUnsupportedRim(SynthesisObjective* objective, double spacing, int max_passes,
                                int max_renders, BlobField* field) {
  int renders = 0;
  double value = 0;
  UMBRA_RETURN_IF_ERROR(objective->Evaluate(*field, &value, nullptr));
  ++renders;
  for (int pass = 0; pass < max_passes; ++pass) {
    std::vector<Blob> blobs = field->blobs();
    std::vector<int> rim, neighbours(blobs.size(), 0);
    for (size_t i = 0; i < blobs.size(); ++i) {
      for (size_t j = 0; j < blobs.size(); ++j)
        neighbours[i] += j != i && (blobs[i].centre - blobs[j].centre).norm() < 1.5 * spacing;
      if (neighbours[i] < 6) rim.push_back(static_cast<int>(i));
    }
    std::stable_sort(rim.begin(), rim.end(), [&](int a, int b) { return neighbours[a] < neighbours[b]; });
    std::vector<bool> removed(blobs.size(), false);
    int removed_count = 0;
    for (int i : rim) {
      if (static_cast<int>(blobs.size()) - removed_count <= 1 || renders >= max_renders) break;
      std::vector<Blob> trial;
      for (size_t j = 0; j < blobs.size(); ++j)
        if (!removed[j] && static_cast<int>(j) != i) trial.push_back(blobs[j]);
      const BlobField candidate(trial, field->sigma0());
      double v = 0;
      UMBRA_RETURN_IF_ERROR(objective->Evaluate(candidate, &v, nullptr));
      ++renders;
      if (v <= value) removed[i] = true, ++removed_count, value = v;
    }
    if (removed_count == 0) break;
    std::vector<Blob> kept;
    for (size_t j = 0; j < blobs.size(); ++j)
      if (!removed[j]) kept.push_back(blobs[j]);
    *field = BlobField(kept, field->sigma0());
  }
  return renders;
}

}  // namespace umbra::recon::synthesis
