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
cmake -S "$src" -B "$tmp/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/consumer" >/dev/null
"$tmp/consumer/consumer" | grep -q "16 measurements x 8 bins"
echo "install test: find_package(Umbra) consumer built and ran"
