// Splitting blobs where the residual says so (the "split" of the paper's add / split / prune moves,
// Iseringhausen & Hullin 2020, section 4.3). Where the deviance summed over a blob's region of the data
// (blob_region.h) exceeds its expectation under Poisson noise (SynthesisObjective::ExpectedBinDeviance) by
// more than `min_z` standard deviations (a deviance sum of N bins has a variance of about 2 N, as chi^2),
// the fit there is poor: the blob is replaced by two children of 0.75 sigma at c +- d e (d = sigma/2 or
// sigma, e = x or y: the lateral directions, since the surfaces face the wall; the weights keep the field
// at c), and the best of the four splits is kept when it lowers the objective. The optimiser then moves the
// children apart where the data has two lobes.
#pragma once

#include <vector>

#include "core/status.h"
#include "recon/synthesis/blob_field.h"
#include "recon/synthesis/synthesis_objective.h"

namespace umbra::recon::synthesis {

struct BlobSplitOptions {
  int max_renders = 40;  // objective evaluations for the trials (four per blob tried)
  int max_blobs = 400;   // no splits beyond this many blobs
  double min_z = 5;      // standard deviations of the region's deviance above its expectation
};

struct BlobSplitReport {
  int tried = 0, split = 0, renders = 0;
};

// (D - E) / sqrt(2 E + 1) of every blob's region, D its deviance and E the expectation, under `predicted`
// (mu on the objective's layout, as ObjectiveEvaluation::predicted).
std::vector<double> BlobResidualScore(const SynthesisObjective& objective, const BlobField& field,
                                      const std::vector<float>& predicted);

// Renders `field` once, then tries the split of the blobs with the largest score under that rendering
// (above min_z, largest first) and keeps those that lower the objective.
Result<BlobSplitReport> SplitWhereResidualIsLarge(SynthesisObjective* objective,
                                                  const BlobSplitOptions& options, BlobField* field);

}  // namespace umbra::recon::synthesis
