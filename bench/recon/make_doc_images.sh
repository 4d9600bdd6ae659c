#!/bin/sh
# Reconstructs the real recordings of ../shared/data with every baseline and NO options (the defaults find
# the direct return, the depth window, the LCT SNR and the surface's noise floor from each capture), copies
# the previews into docs/images (docs/reconstruction.md shows them), and shows the one flag that still helps.
# With SYNTHESIS=1 it also runs synthesis (minutes per capture; docs/synthesis.md, Real data) on the exit
# sign (also with the sensor response diagnosed on it), the SU and the galvo capture, with the gates it
# needs (it does not model the direct wall return), and prints each run's CPU and wall seconds. METHODS
# overrides the baselines run (e.g. METHODS="lct phasor").
# Usage: [SYNTHESIS=1] [METHODS="..."] bench/recon/make_doc_images.sh BUILD_DIR [OUT_DIR]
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

METHODS=${METHODS:-bp fbp lct fk phasor}
for m in $METHODS; do
  run exit_sign "" $m "$DATA/lct/data_exit_sign.mat"
  run s_u "" $m "$DATA/lct/data_s_u.mat"
  run chart "" $m "$DATA/lct/data_resolution_chart_40cm.mat"
done
# The SU letters are retroreflective: z^2 instead of z^4 keeps lct from favouring the far U.
run s_u _retro lct "$DATA/lct/data_s_u.mat" --retroreflective
# The raw galvo non-confocal capture: its wall is within 3 cm of z = 0, which lct and fk take through the
# midpoint cube's first-order height correction (docs/reconstruction.md).
for m in $METHODS; do
  run galvo "" $m "$DATA/galvo-nonconfocal"
done

if [ "${SYNTHESIS:-0}" = 1 ]; then
  timed() {  # name input options...: synthesis with its CPU (user + sys) and wall seconds
    name=$1; input=$2; shift 2
    dir="$OUT/${name}_synthesis"
    /usr/bin/time -f "$name synthesis: %U s user + %S s sys CPU, %e s wall" \
      "$UMBRA" reconstruct --method synthesis --in "$input" --out "$dir" --quiet --force "$@" > /dev/null
    for f in mip depth streaks; do cp "$dir/$f.png" "$IMAGES/${name}_synthesis_$f.png"; done
  }
  # The paper's preparation: 4 ps summed to 16 ps, the first 600 native bins (0.72 m of path) gated.
  timed exit_sign "$DATA/lct/data_exit_sign.mat" --downsample 4 --gate 0.72
  # The .mat states no sensor response, so the fit renders without one; the same capture with the response
  # umbra diagnose measured on it (docs/diagnosis.md: a 0.28 share in a 166 ps tail, 0.178 background
  # counts per 16 ps bin) in exit_sign_sensor.json (docs/synthesis.md, Real data).
  "$UMBRA" convert "$DATA/lct/data_exit_sign.mat" "$OUT/exit_sign_sensor.h5" --force --quiet \
    --calibration "$ROOT/bench/recon/exit_sign_sensor.json" > /dev/null
  timed exit_sign_sensor "$OUT/exit_sign_sensor.h5" --downsample 4 --gate 0.72
  timed s_u "$DATA/lct/data_s_u.mat" --downsample 4 --gate 0.72
  # Gate and region of the baselines' galvo commands (docs/reconstruction.md).
  timed galvo "$DATA/galvo-nonconfocal" --gate 0.4 --volume -1.0,0.5,-0.9,0.9,0.8,1.8 --voxels 64
fi
