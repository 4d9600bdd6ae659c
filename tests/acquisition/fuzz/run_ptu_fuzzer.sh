#!/bin/sh
# Builds the libFuzzer target for the PTU/PHU readers and the TTTR record decoder with clang++
# (-fsanitize=fuzzer,address,undefined) and runs it for a bounded time on a seed corpus cut from the real
# recordings. Usage: run_ptu_fuzzer.sh SOURCE_DIR WORK_DIR SECONDS [SHARED_DATA_DIR]
# Exit status: 0 when the fuzzer found nothing in the time given, 1 when it found a fault (-error_exitcode:
# libFuzzer's default, 77, is the code CTest reads as skipped).
# UMBRA_VERSION (set by the CMake test from project(VERSION)) is compiled into core/version.cpp.
set -eu
src=$1
work=$2
seconds=$3
data=${4:-}
. "$src/tests/acquisition/fuzz/build_fuzzer.sh"
build_fuzzer "$src" "$work" "$work/ptu_fuzzer" \
  "core/status.cpp core/atomic_file.cpp core/communicator.cpp core/file_head.cpp core/file_paths.cpp core/version.cpp
  core/tttr/record_format.cpp core/tttr/record_codec.cpp core/tttr/event_codec.cpp acquisition/ptu_header.cpp
  acquisition/ptu_file.cpp acquisition/file_byte_source.cpp acquisition/phu_file.cpp acquisition/point_options.cpp
  acquisition/t3_histogrammer.cpp acquisition/t2_histogrammer.cpp tests/acquisition/fuzz/ptu_fuzz_target.cpp
  tests/acquisition/fuzz/ptu_fuzzer.cpp" \
  "-DUMBRA_VERSION=\"${UMBRA_VERSION:-unknown}\"" "-lfmt"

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
exec "$work/ptu_fuzzer" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
  -error_exitcode=1 -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus"
