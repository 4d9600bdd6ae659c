// The fitted surface seen from the wall: where each column (x, y) along +z first enters the level set of a
// blob field, and the surface's albedo there (what depth.png and albedo.png of synthesis show).
#pragma once

#include "core/image.h"
#include "core/volume.h"
#include "recon/synthesis/blob_field.h"

namespace umbra::recon::synthesis {

// Depth along +z of the first point of the column (x, y) where the field reaches its level, searched over
// [z0, z1] in steps of `step` and refined by bisection; NaN when it does not.
double FrontDepth(const BlobField& field, double x, double y, double z0, double z1, double step);

// The albedo A(x) (BlobField::Albedo) at the front of every column of `grid` (its x, y voxel centres,
// searched over its z range in quarter voxels); NaN where the column misses the surface. Laid out as the
// depth maps (recon/surface.h: ImageCol, ImageRow), so that its pixels lie behind depth.png's.
Image FrontAlbedoMap(const BlobField& field, const Volume& grid);

}  // namespace umbra::recon::synthesis
