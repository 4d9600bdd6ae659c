# Sourced by the run_*_fuzzer.sh scripts: builds one libFuzzer binary with clang++
# (-fsanitize=fuzzer,address,undefined), recompiling an object (through ccache when installed) only when its
# source or any header of core/, acquisition/ or a fuzz folder is newer.
# build_fuzzer SOURCE_DIR WORK_DIR OUTPUT "SOURCES" "EXTRA_FLAGS" "LIBS"; exits 77 when clang++ is missing.
build_fuzzer() {
  src=$1 work=$2 output=$3 sources=$4 extra_flags=$5 libs=$6
  cxx=$(command -v clang++ || command -v clang++-14 || true)
  if [ -z "$cxx" ]; then
    echo "clang++ not found: cannot build the libFuzzer target" >&2
    exit 77
  fi
  launcher=$(command -v ccache || true)
  mkdir -p "$work/obj" "$work/corpus"
  flags="-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I$src $extra_flags"
  objects=""
  for s in $sources; do
    o="$work/obj/$(echo "$s" | tr / _).o"
    if [ ! -f "$o" ] || [ "$src/$s" -nt "$o" ] || [ -n "$(find "$src/core" "$src/acquisition" "$src/tests/acquisition/fuzz" "$src/tests/core/fuzz" -name '*.h' -newer "$o" 2>/dev/null | head -1)" ]; then
      $launcher "$cxx" $flags -c "$src/$s" -o "$o"
    fi
    objects="$objects $o"
  done
  "$cxx" -fsanitize=fuzzer,address,undefined $objects $libs -o "$output"
}
