#!/bin/sh
# Reconstructs the real recordings of ../shared/data with every baseline and NO options (the defaults find
# the direct return, the depth window, the LCT SNR and the surface's noise floor from each capture), copies
# the previews into docs/images (docs/reconstruction.md shows them), and shows the one flag that still helps.
# Usage: bench/recon/make_doc_images.sh BUILD_DIR [OUT_DIR]
set -eu
BUILD=${1:?build folder}
OUT=${2:-/tmp/umbra-recon-docs}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DATA=${UMBRA_SHARED_DATA:-$ROOT/../shared/data}
UMBRA="$BUILD/tools/umbra"
IMAGES="$ROOT/docs/images"
mkdir -p "$OUT" "$IMAGES"

run() {  # name tag method input options...
  name=$1; tag=$2; method=$3; input=$4; shift 4
  dir="$OUT/${name}_$method$tag"
  "$UMBRA" reconstruct --method "$method" --in "$input" --out "$dir" --quiet --force "$@" > /dev/null
  cp "$dir/mip.png" "$IMAGES/${name}_${method}${tag}_mip.png"
  cp "$dir/depth.png" "$IMAGES/${name}_${method}${tag}_depth.png"
  echo "$name $method$tag: depth range $(tr -d ' \n' < "$dir/report.json" | grep -o '"depth_range_m":\[[^]]*\]' | cut -d: -f2)"
}

for m in bp fbp lct fk phasor; do
  run exit_sign "" $m "$DATA/lct/data_exit_sign.mat"
  run s_u "" $m "$DATA/lct/data_s_u.mat"
  run chart "" $m "$DATA/lct/data_resolution_chart_40cm.mat"
done
# The SU letters are retroreflective: z^2 instead of z^4 keeps lct from favouring the far U.
run s_u _retro lct "$DATA/lct/data_s_u.mat" --retroreflective
# The raw galvo non-confocal capture: its wall is within 3 cm of z = 0, which lct and fk take through the
# midpoint cube's first-order height correction (docs/reconstruction.md).
for m in bp fbp lct fk phasor; do
  run galvo "" $m "$DATA/galvo-nonconfocal"
done
