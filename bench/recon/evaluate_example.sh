#!/usr/bin/env bash
# Scores lct, fk and phasor on the simulated letter T at 32x32 and 64x64 against its mesh (docs/reconstruction.md).
#   bench/recon/evaluate_example.sh BUILD_DIR [OUT_DIR]
set -euo pipefail
build=${1:?usage: evaluate_example.sh BUILD_DIR [OUT_DIR]}
out=${2:-/tmp/umbra-recon-eval}
"$build/bench/recon/evaluate_example" "$out" 32 64
for n in 32 64; do
  for m in lct fk phasor; do
    extra=()
    if [ "$m" = phasor ]; then extra=(--volume -0.4,0.4,-0.4,0.4,0.3,0.7 --voxels 64); fi
    "$build/tools/umbra" reconstruct --method "$m" --in "$out/T_$n.h5" --out "$out/${m}_$n" "${extra[@]}" --quiet --force >/dev/null
    "$build/tools/umbra" evaluate --recon "$out/${m}_$n" --truth "$out/T.ply" --out "$out/${m}_$n.json" --quiet --force >/dev/null
    python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(sys.argv[2], sys.argv[3], *(f'{k}={j[k]:.4g}' for k in ('coverage','median_abs_depth_error_m','mean_abs_depth_error_m','mean_depth_error_m','excess_fraction')))" "$out/${m}_$n.json" "$n" "$m"
  done
done
