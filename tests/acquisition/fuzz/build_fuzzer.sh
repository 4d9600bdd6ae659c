# Sourced by the run_*_fuzzer.sh scripts: builds one libFuzzer target of cmake/UmbraFuzz.cmake in a clang++
# build of the project (-DUMBRA_FUZZ=ON: every object compiled with -fsanitize=fuzzer-no-link,address,
# undefined), configured on first use in UMBRA_FUZZ_BUILD (default WORK_DIR/build). The targets link clang-built static libraries of the
# libraries' own source lists, so no list of sources is kept here; Ninja builds only what the fuzzer needs
# (umbra_core, and for the acquisition fuzzers the acquisition readers) and recompiles only what changed.
# Objects go through ccache with paths taken relative to the source tree and the working directory left
# out of the hash, so another build directory or worktree of the same sources hits the cache.
# build_fuzzer SOURCE_DIR WORK_DIR TARGET: sets `fuzzer` to the built binary and makes WORK_DIR/corpus;
# exits 77 when clang++ is missing.
build_fuzzer() {
  src=$(cd "$1" && pwd) build=${UMBRA_FUZZ_BUILD:-$2/build} target=$3
  mkdir -p "$2/corpus"
  cxx=$(command -v clang++ || command -v clang++-14 || true)
  cc=$(command -v clang || command -v clang-14 || true)
  if [ -z "$cxx" ] || [ -z "$cc" ]; then
    echo "clang++ not found: cannot build the libFuzzer target" >&2
    exit 77
  fi
  export CCACHE_BASEDIR="$src" CCACHE_NOHASHDIR=1
  if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$src" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
      -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DUMBRA_FUZZ=ON -DUMBRA_BUILD_TESTS=OFF \
      -DUMBRA_BUILD_BENCH=OFF -DUMBRA_PYTHON=OFF >"$build.configure.log" 2>&1 ||
      { cat "$build.configure.log" >&2; exit 1; }
  fi
  cmake --build "$build" --target "$target" -j "${UMBRA_FUZZ_JOBS:-2}"
  fuzzer="$build/$target"
}
