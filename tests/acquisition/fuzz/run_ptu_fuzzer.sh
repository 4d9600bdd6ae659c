#!/bin/sh
# Builds the libFuzzer target for the PTU/PHU readers and the TTTR record decoder with clang++
# (-fsanitize=fuzzer,address,undefined; build_fuzzer.sh) and runs it for a bounded time on a seed corpus
# cut from the real recordings. Usage: run_ptu_fuzzer.sh SOURCE_DIR WORK_DIR SECONDS [SHARED_DATA_DIR]
# Exit status: 0 when the fuzzer found nothing in the time given, 1 when it found a fault (-error_exitcode:
# libFuzzer's default, 77, is the code CTest reads as skipped).
set -eu
src=$1 work=$2 seconds=$3
data=${4:-}
. "$src/tests/acquisition/fuzz/build_fuzzer.sh"
build_fuzzer "$src" "$work" ptu_fuzzer

# Seeds: the headers and first records of the real recordings (their record counts then disagree with
# the size, which the fuzzer learns to fix), plus whole small prefixes.
if [ -n "$data" ] && [ -d "$data/picoquant" ]; then
  for f in "$data"/picoquant/*.ptu; do
    b=$(basename "$f" .ptu)
    head -c 6000 "$f" > "$work/corpus/$b-head"
    head -c 16384 "$f" > "$work/corpus/$b-16k"
  done
fi
printf 'PQTTTR\0\0001.0.00\0\0' > "$work/corpus/magic-only"
exec "$fuzzer" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
  -error_exitcode=1 -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus"
