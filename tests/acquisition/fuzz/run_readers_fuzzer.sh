#!/bin/sh
# Builds the libFuzzer target for the mesh, sensor model, scan plan and .mat layout readers with clang++
# (-fsanitize=fuzzer,address,undefined; build_fuzzer.sh) and runs it for a bounded time on a seed corpus
# of good files.
# Usage: run_readers_fuzzer.sh SOURCE_DIR WORK_DIR SECONDS
# Exit status: 0 when the fuzzer found nothing in the time given, 1 when it found a fault (-error_exitcode:
# libFuzzer's default, 77, is the code CTest reads as skipped).
set -eu
src=$1 work=$2 seconds=$3
. "$src/tests/acquisition/fuzz/build_fuzzer.sh"
build_fuzzer "$src" "$work" readers_fuzzer

# Seeds: the first byte picks the reader (0 PLY, 1 OBJ, 2 sensor model, 3 scan plan, 4 .mat layout).
printf '\000ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 1\n1 0 1\n0 1 1\n3 0 1 2\n' \
  > "$work/corpus/ply"
printf '\001v 0 0 1\nv 1 0 1\nv 0 1 1\nf 1 2 3\n' > "$work/corpus/obj"
printf '\002{"irf": {"sigma_ps": 30}, "dark_count_rate_hz": 100, "dead_time_ns": 80, "gain": [1, 2]}' \
  > "$work/corpus/sensor"
printf '\003{"mode": "confocal", "grid": [3, 2], "wall_size_m": 0.6, "dwell_s": 0.01, "bins": 64, "bin_width_ps": 128}' \
  > "$work/corpus/plan"
for m in "$src"/tests/acquisition/fuzz/seeds/*.mat; do
  [ -f "$m" ] && { printf '\004'; cat "$m"; } > "$work/corpus/$(basename "$m")"
done
exec "$fuzzer" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
  -error_exitcode=1 -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus"
