#!/bin/sh
# Builds the libFuzzer target for the HDF5 readers (native, tal and Zaragoza captures, volumes) with clang++
# (-fsanitize=fuzzer,address,undefined; build_fuzzer.sh) and runs it for a bounded time on the checked-in
# seed files. Each input is read in a forked child; a fault inside libhdf5 is printed and not counted (hdf5_fuzz_target.h).
# Usage: run_hdf5_fuzzer.sh SOURCE_DIR WORK_DIR SECONDS
# Exit status: 0 when the fuzzer found nothing in the time given, 1 when it found a fault (-error_exitcode:
# libFuzzer's default, 77, is the code CTest reads as skipped).
set -eu
src=$1 work=$2 seconds=$3
. "$src/tests/acquisition/fuzz/build_fuzzer.sh"
build_fuzzer "$src" "$work" hdf5_fuzzer
cp "$src"/tests/core/fuzz/seeds/* "$work/corpus/"
# -fork is not used: the target forks per input itself. The child bounds its own time (20 s, below -timeout)
# and its allocations (1 GiB, hdf5_fuzz_target.cpp), so libFuzzer's malloc limit is lifted out of the way.
exec "$fuzzer" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -malloc_limit_mb=1048576 -timeout=60 \
  -error_exitcode=1 -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus"
