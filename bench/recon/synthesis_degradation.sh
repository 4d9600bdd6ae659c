#!/usr/bin/env bash
# Degradation study of analysis-by-synthesis against lct (issue 10, after Iseringhausen & Hullin 2020,
# figures 3.14-3.17): the simulated mannequin at 0.5 m, confocal, at lower spatial resolution (16x16 -> 4x4
# -> 2x2), lower temporal resolution (256 -> 32 -> 8 bins over the same 8.2 ns) and Poisson noise of
# relative L2 norm 15 %, 26 %, 47 %, 82 %, 150 %; then a glossy mannequin (Blinn-Phong, specular weight 0.5,
# shininess 50; synthesis renders with the same BRDF, 10 iterations per level) and a concave bowl (0.3 m across at 0.5 m) at 30 % and
# 100 % albedo, path traced with up to 5 bounces (interreflections in the data, not in the model). One line
# per method and case: coverage, median absolute depth error, excess, or the error (docs/synthesis.md). The
# spatial and temporal cases also score both methods on the reference 16 x 16 raster ("lct@16": lct's
# depth map resampled, nearest neighbour; "synthesis@16": the fitted mesh ray-cast from the wall points),
# since the 2 x 2 raster's pixel centres miss the mannequin.
#   bench/recon/synthesis_degradation.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: synthesis_degradation.sh BUILD_DIR}
bench="$build/bench/recon/synthesis_bench"
run() {
  echo "== $*"
  "$bench" --scene builtin:mannequin --size 0.5 --depth 0.5 "$@" 2>&1 | grep -E '^(lct|synthesis)' || true
}
bowl() {
  echo "== bowl $*"
  "$bench" --scene builtin:bowl --size 0.3 --depth 0.5 --path-traced 5 "$@" 2>&1 | grep -E '^(lct|synthesis)' || true
}
for g in 16 4 2; do run --grid "$g" --score-grid 16; done
for b in 32 8; do run --bins "$b" --score-grid 16; done
for r in 0.15 0.26 0.47 0.82 1.5; do run --rel-noise "$r"; done
run --glossy 0.5 --iterations 10  # the glossy gradient (dual numbers) is ~10x the Lambertian adjoint's cost
for a in 0.3 1.0; do bowl --albedo "$a"; done
