#!/usr/bin/env bash
# Installs the build into a temporary prefix and builds a separate project against it with find_package(Umbra).
set -euo pipefail
build="$1"
src="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/consumer"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
test -x "$tmp/prefix/bin/umbra"
"$tmp/prefix/bin/umbra" --help >/dev/null
# Only public headers are installed: no module's internal/ folder.
internal="$(find "$tmp/prefix/include/umbra" -path '*/internal*')"
if [ -n "$internal" ]; then
  echo "install test: internal headers were installed:" >&2
  echo "$internal" >&2
  exit 1
fi
cmake -S "$src" -B "$tmp/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DUMBRA_INCLUDE_ROOT="$tmp/prefix/include" >/dev/null
cmake --build "$tmp/consumer" >/dev/null
"$tmp/consumer/consumer" | grep -q "16 measurements x 8 bins"
# The Python package, when built: installed into the prefix's Python path and importable from there.
python="${2:-}"
if [ -n "$python" ]; then
  (cd "$tmp" && PYTHONPATH="$tmp/prefix/$3" "$python" -c \
    "import umbra; assert umbra.__file__.startswith('$tmp/prefix/'); assert 'lct' in umbra.methods()")
  echo "install test: the umbra Python package imports from $3"
fi
echo "install test: find_package(Umbra) consumer built against every installed header and ran"
