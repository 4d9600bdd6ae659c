// The final rim pruning of the synthesis fit (the "prune" of the paper's add / split / prune moves,
// Iseringhausen & Hullin 2020, section 4.3, applied to the surface's rim after the last level).
//
// Blobs on the rim of the fitted surface (fewer than 6 others within 1.5 seed spacings; an interior blob of
// the seed grid has 8) that the data do not support: removing one does not raise the objective. The level
// set of a blob union reaches about one blob radius past its outermost centres, and blobs seeded from a
// baseline's blur or added from the residual's smear spill past the object's rim. Each pass tests the rim,
// outermost (fewest neighbours) first, one trial per blob; passes peel the rim until one removes nothing,
// within `max_trials` (so that the pruning costs a bounded share of the fit).
//
// A trial need not render the whole candidate surface: with visibility held fixed the three-bounce
// transport is a sum over faces, and removing a blob changes only the faces within its cut-off radius, so
// the candidate's transport is the current one minus that of the faces it loses plus that of the faces it
// gains (renders of the changed faces only; on the exit sign about a sixth of the surface). Each estimate
// carries a bound on its error (every bin's transport to 1e-6 of the terms summed into it: the float
// kernel and the float histograms, with a wide margin; weighted by |dD/da|), and a trial is decided on the
// estimates only where the candidate's and the current surface's ranges do not overlap; otherwise both are
// rendered whole and compared exactly. So the decisions, and the resulting field, are those of a full render
// per trial (RimPruningOptions::partial_renders = false).
#pragma once

#include "core/status.h"
#include "recon/synthesis/blob_field.h"
#include "recon/synthesis/synthesis_objective.h"

namespace umbra::recon::synthesis {

struct RimPruningOptions {
  double spacing = 0;  // the seed lattice's spacing (metres): rim blobs have < 6 others within 1.5 of it
  int max_passes = 2;
  int max_trials = 0;  // objective evaluations (the first, of the field as it is, included)
  // Trials by the changed faces (above); false: a full render per trial (the reference the tests compare
  // the fast path with).
  bool partial_renders = true;
};

struct RimPruningReport {
  int removed = 0;
  int trials = 0;             // evaluations as the full-render path makes them (the budget counts these)
  int full_renders = 0;       // renders of a whole candidate surface
  int partial_renders = 0;    // renders of the faces a removal loses or gains (up to two per trial)
  double rendered_faces = 0;  // faces rendered in all, whole surfaces and parts (the cost)
};

Result<RimPruningReport> PruneUnsupportedRim(SynthesisObjective* objective, const RimPruningOptions& options,
                                             BlobField* field);

}  // namespace umbra::recon::synthesis
