#include "recon/synthesis/blob_split.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "recon/synthesis/blob_region.h"

namespace umbra::recon::synthesis {

std::vector<double> BlobResidualScore(const SynthesisObjective& objective, const BlobField& field,
                                      const std::vector<float>& predicted) {
  std::vector<double> score(field.num_blobs(), 0.0);
  std::vector<double> bin_deviance(predicted.size()), bin_expected(predicted.size());
  for (size_t k = 0; k < predicted.size(); ++k) {
    bin_deviance[k] = objective.BinDeviance(k, predicted[k]);
    bin_expected[k] = objective.ExpectedBinDeviance(k, predicted[k]);
  }
  for (int i = 0; i < field.num_blobs(); ++i) {
    double deviance = 0, expected = 0;
    ForEachBinOfBlob(objective.observed(), field.blobs()[i], [&](size_t k) {
      deviance += bin_deviance[k];
      expected += bin_expected[k];
    });
    score[i] = (deviance - expected) / std::sqrt(2.0 * expected + 1.0);
  }
  return score;
}

Result<BlobSplitReport> SplitWhereResidualIsLarge(SynthesisObjective* objective,
                                                  const BlobSplitOptions& options, BlobField* field) {
  BlobSplitReport report;
  double value = 0;
  ObjectiveEvaluation current;
  UMBRA_RETURN_IF_ERROR(objective->Evaluate(*field, &value, nullptr, &current));
  ++report.renders;
  const std::vector<double> score = BlobResidualScore(*objective, *field, current.predicted);
  std::vector<int> order(field->num_blobs());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[a] > score[b]; });
  std::vector<Blob> blobs = field->blobs();
  for (int i : order) {
    if (score[i] < options.min_z || report.renders + 4 > options.max_renders ||
        static_cast<int>(blobs.size()) >= options.max_blobs)
      break;
    ++report.tried;
    const Blob parent = blobs[i];
    // Children of 0.75 sigma at c +- d e, d = sigma/2 or sigma, weighted so that the field at c is kept:
    // 2 w' exp(-d^2 / (2 (0.75 sigma)^2)) = w.
    const double sigma = 0.75 * parent.sigma;
    double best = value;
    std::vector<Blob> chosen;
    const Eigen::Vector3d lateral[2] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
    for (const double d : {0.5 * parent.sigma, parent.sigma})
      for (const Eigen::Vector3d& e : lateral) {
        const double weight = 0.5 * parent.weight * std::exp(0.5 * d * d / (sigma * sigma));
        std::vector<Blob> trial = blobs;  // the first child in the parent's place, the second appended
        trial[i] = {parent.centre - d * e, sigma, weight, parent.albedo};
        trial.push_back({parent.centre + d * e, sigma, weight, parent.albedo});
        double v = 0;
        UMBRA_RETURN_IF_ERROR(
            objective->Evaluate(BlobField(trial, field->sigma0(), field->level()), &v, nullptr));
        ++report.renders;
        if (v < best) best = v, chosen = std::move(trial);
      }
    if (!chosen.empty()) blobs = std::move(chosen), value = best, ++report.split;
  }
  if (report.split > 0) *field = BlobField(blobs, field->sigma0(), field->level());
  return report;
}

}  // namespace umbra::recon::synthesis
