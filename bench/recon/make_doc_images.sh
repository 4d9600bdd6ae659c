#!/bin/sh
# Reconstructs the real recordings of ../shared/data with every baseline and copies the previews into
# docs/images (docs/reconstruction.md shows them). Usage: bench/recon/make_doc_images.sh BUILD_DIR [OUT_DIR]
set -eu
BUILD=${1:?build folder}
OUT=${2:-/tmp/umbra-recon-docs}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DATA=${UMBRA_SHARED_DATA:-$ROOT/../shared/data}
UMBRA="$BUILD/tools/umbra"
IMAGES="$ROOT/docs/images"
mkdir -p "$OUT" "$IMAGES"

run() {  # name method input options...
  name=$1; method=$2; input=$3; shift 3
  "$UMBRA" reconstruct --method "$method" --in "$input" --out "$OUT/${name}_$method" --quiet "$@" > /dev/null
  cp "$OUT/${name}_$method/mip.png" "$IMAGES/${name}_${method}_mip.png"
  cp "$OUT/${name}_$method/depth.png" "$IMAGES/${name}_${method}_depth.png"
  echo "$name $method: $(grep -o '"total": [0-9.]*' "$OUT/${name}_$method/report.json" | tail -1)"
}

# O'Toole et al. 2018 confocal captures: 4 ps -> 16 ps (the paper's code), direct light gated (600 native bins).
LCT="--downsample 4 --gate 0.72"
for m in lct fk fbp phasor; do
  run exit_sign $m "$DATA/lct/data_exit_sign.mat" $LCT --volume -0.4,0.4,-0.4,0.4,0.5,1.1
done
for m in lct fk; do
  run s_u $m "$DATA/lct/data_s_u.mat" $LCT --retroreflective --volume -0.35,0.35,-0.35,0.35,0.4,1.2
done
for m in fbp phasor; do
  run s_u $m "$DATA/lct/data_s_u.mat" $LCT --volume -0.35,0.35,-0.35,0.35,0.4,1.2
done
for m in lct fk fbp phasor; do
  run chart $m "$DATA/lct/data_resolution_chart_40cm.mat" --downsample 4 --gate 0.6 \
    --volume -0.2,0.2,-0.2,0.2,0.3,0.6
done
# The raw galvo non-confocal capture (irregular wall, wall legs in the time axis): direct summation.
GALVO="--gate 0.4 --volume -1.0,0.5,-0.9,0.9,0.8,1.8 --voxels 64"
for m in bp fbp phasor; do
  run galvo $m "$DATA/galvo-nonconfocal" $GALVO
done
