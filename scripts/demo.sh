#!/usr/bin/env bash
# The README's main job: installs, builds, simulates a confocal capture of the built-in hidden letter "T"
# behind a 1 m relay wall, reconstructs it with LCT, and lists the output files.
# Outputs go to out/demo/ (or $1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/demo}"
"$root/scripts/build.sh"
umbra="${UMBRA_BUILD_DIR:-$root/build}/tools/umbra"
mkdir -p "$out"
"$umbra" simulate --scene builtin:T --depth 0.6 --scene-size 0.5 --confocal --grid 32x32 --wall-size 1.0 \
  --bins 512 --bin-width-ps 16 --photons 20000 --seed 1 --out "$out/capture.h5" --streak-png "$out/streak.png" --force
"$umbra" info "$out/capture.h5"
"$umbra" reconstruct --method lct --in "$out/capture.h5" --out "$out/recon" --force
echo
echo "outputs in $out:"
find "$out" -type f | sort | sed 's/^/  /'
echo "look at: $out/recon/depth.png and $out/recon/mip.png"
