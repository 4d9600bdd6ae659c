#!/usr/bin/env bash
# Degradation study of analysis-by-synthesis against lct (issue 10, after Iseringhausen & Hullin 2020,
# figures 3.14-3.17): the simulated mannequin at 0.5 m, confocal, at lower spatial resolution (16x16 -> 4x4
# -> 2x2), lower temporal resolution (256 -> 32 -> 8 bins over the same 8.2 ns) and Poisson noise of
# relative L2 norm 15 %, 26 %, 47 %, 82 %, 150 %. One line per method and case: coverage, median absolute
# depth error, excess (docs/synthesis.md).
#   bench/recon/synthesis_degradation.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: synthesis_degradation.sh BUILD_DIR}
bench="$build/bench/recon/synthesis_bench"
run() {
  echo "== $*"
  "$bench" --scene builtin:mannequin --size 0.5 --depth 0.5 "$@" | grep -E '^(lct|synthesis) '
}
for g in 16 4 2; do run --grid "$g"; done
for b in 32 8; do run --bins "$b"; done
for r in 0.15 0.26 0.47 0.82 1.5; do run --rel-noise "$r"; done
