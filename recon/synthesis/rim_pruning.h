// The final rim pruning of the synthesis fit (the "prune" of the paper's add / split / prune moves,
// Iseringhausen & Hullin 2020, section 4.3, applied to the surface's rim after the last level).
#pragma once

#include "core/status.h"
#include "recon/synthesis/blob_field.h"
#include "recon/synthesis/synthesis_objective.h"

namespace umbra::recon::synthesis {

// Blobs on the rim of the fitted surface (fewer than 6 others within 1.5 seed spacings; an interior blob of
// the seed grid has 8) that the data do not support: removing one does not raise the objective. The level
// set of a blob union reaches about one blob radius past its outermost centres, and blobs seeded from a
// baseline's blur or added from the residual's smear spill past the object's rim. Each pass tests the rim,
// outermost (fewest neighbours) first, one render per blob; passes peel the rim until one removes nothing,
// within `max_renders` (so that the pruning costs a bounded share of the fit). Returns the renders made.
Result<int> PruneUnsupportedRim(SynthesisObjective* objective, double spacing, int max_passes,
                                int max_renders, BlobField* field);

}  // namespace umbra::recon::synthesis
